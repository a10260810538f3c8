"""The forked helper of :mod:`wrenchplan.beside`: the same value, logs, warnings, output and
exceptions as the call made here; and a plan with the unoptimised state forked equals the
plan computed in one process, to the bit."""

from __future__ import annotations

import logging
import os
import threading
import time
import warnings

import numpy as np
import pytest

from wrenchplan.solve.algorithm import solve_task
from wrenchplan.beside import beside, can_fork
from wrenchplan.errors import FrameNotFound, NumericalError
from wrenchplan.io.task_file import read_task
from conftest import TINY_TASK

pytestmark = pytest.mark.skipif(not can_fork(), reason="needs fork, 2 CPUs and no other threads at collection")


class _Keep(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.lines = []

    def emit(self, record):
        self.lines.append((record.levelno, record.getMessage()))


@pytest.fixture
def kept():
    log = logging.getLogger("wrenchplan")
    handler, level = _Keep(), log.level
    log.addHandler(handler)
    log.setLevel(logging.DEBUG)
    yield handler.lines
    log.removeHandler(handler)
    log.setLevel(level)


def _work(n):
    log = logging.getLogger("wrenchplan.test")
    log.info("working on %d", n)
    rng = np.random.default_rng(n)
    A = rng.standard_normal((n, n)) + n * np.eye(n)
    warnings.warn(f"a warning about {n}", UserWarning)
    print(f"printed {n}")
    log.warning("done with %d", n)
    return {"x": np.linalg.solve(A, rng.standard_normal(n)), "pid": os.getpid()}


def test_forked_call_equals_the_call_here(kept, capsys):
    here = beside(_work, 7, fork=False)
    assert not here.forked
    with pytest.warns(UserWarning, match="a warning about 7"):
        a = here.result()
    out_here = capsys.readouterr().out
    logs_here = list(kept)
    kept.clear()
    job = beside(_work, 7, fork=True)
    assert job.forked
    with pytest.warns(UserWarning, match="a warning about 7"):
        b = job.result()
    assert b["pid"] != os.getpid() == a["pid"]  # it did run elsewhere
    assert np.array_equal(a["x"], b["x"])
    assert kept == logs_here == [(logging.INFO, "working on 7"), (logging.WARNING, "done with 7")]
    assert capsys.readouterr().out == out_here == "printed 7\n"
    assert job.seconds > 0.0


def _raise(kind):
    if kind == "numerical":
        raise NumericalError("singular Kbar at vertex 3")
    raise FrameNotFound("hand", ["a", "b"])  # its __init__ does not take its own args back


def test_exceptions_come_back():
    with pytest.raises(NumericalError, match="singular Kbar at vertex 3"):
        beside(_raise, "numerical", fork=True).result()
    # one that cannot be unpickled: the call is made here instead, so its own type comes back
    with pytest.raises(FrameNotFound, match="frame 'hand'"):
        beside(_raise, "frame", fork=True).result()


def _warn_here():
    warnings.warn("the same location", UserWarning)


def test_a_warning_is_shown_once_per_location_across_parent_and_child():
    with warnings.catch_warnings(record=True) as shown:
        warnings.simplefilter("default")
        _warn_here()  # shown
        beside(_warn_here, fork=True).result()  # the same location: not again
        _warn_here()
        assert len(shown) == 1
    with warnings.catch_warnings(record=True) as shown:
        warnings.simplefilter("default")
        beside(_warn_here, fork=True).result()  # first here: shown, then the parent's is not
        _warn_here()
        assert len(shown) == 1 and "the same location" in str(shown[0].message)


def test_a_child_that_dies_is_replaced_by_the_call_here():
    parent = os.getpid()

    def fragile():
        if os.getpid() != parent:
            os._exit(3)  # dies without an answer
        return 42

    assert beside(fragile, fork=True).result() == 42


def test_cancel_stops_the_child():
    job = beside(time.sleep, 60, fork=True)
    proc = job.proc
    job.cancel()
    assert job.proc is None and not proc.is_alive() and proc.exitcode is not None
    job.cancel()  # idempotent


def test_no_fork_from_a_threaded_process():
    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert not can_fork() and not beside(_work, 3).forked
    finally:
        stop.set()
        t.join()


def test_plan_with_the_unoptimized_state_forked_is_the_same(tiny):
    task = read_task(TINY_TASK)
    a = solve_task(task, tiny, fork=False)
    b = solve_task(task, tiny, fork=True)
    for x, y in ((a.optimized, b.optimized), (a.unoptimized, b.unoptimized)):
        for field in ("q", "tau_a", "f_c", "K_a"):
            assert np.array_equal(getattr(x.state, field), getattr(y.state, field))
        assert x.verdict.to_dict() == y.verdict.to_dict()
    assert b.timings["total"] > 0.0 and a.timings["unoptimized"] > 0.0


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/status") as fh:
            return not any(line.startswith("State:") and "Z" in line.split()[1] for line in fh)
    except FileNotFoundError:
        return False


def test_the_child_dies_with_its_parent(tmp_path):
    """An answer larger than a pipe's buffer used to block an orphaned child in its write for
    ever (a killed `wrenchplan report` or server left it holding the server's socket)."""
    import subprocess
    import sys

    script = tmp_path / "parent.py"
    script.write_text(
        "import time\n"
        "from wrenchplan.beside import beside\n"
        "def big():\n"
        "    time.sleep(0.5)\n"
        "    return b'x' * 4_000_000\n"
        "h = beside(big, fork=True)\n"
        "print(h.proc.pid, flush=True)\n"
        "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    child = None
    try:
        child = int(parent.stdout.readline())
        assert _alive(child)
        parent.kill()
        parent.wait(timeout=10)
        deadline = time.monotonic() + 10
        while _alive(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive(child)
    finally:
        parent.kill()
        if child is not None and _alive(child):  # leave no orphan behind a failure
            os.kill(child, 9)


def test_a_childs_exception_carries_its_traceback():
    def deep():
        raise NumericalError("deep inside the child")

    def fn():
        return deep()

    h = beside(fn, fork=True)
    assert h.forked
    with pytest.raises(NumericalError, match="deep inside") as info:
        h.result()
    notes = "\n".join(getattr(info.value, "__notes__", []))
    assert "in the forked helper" in notes and "in deep" in notes
