"""Run one independent computation in a forked child while this process goes on.

Algorithm 1's unoptimised comparison state (:mod:`.unoptimized`) depends only on the IK
result, not on (3.33)/(3.34): on a machine with a spare core it can run beside them; the
report's polytope and vertex figures likewise beside its other figures
(:mod:`wrenchplan.report.build`).
:func:`beside` forks (the child shares the parent's model, no pickling of pinocchio or
coal objects), and :meth:`Beside.result` returns what the child computed, as if the call
had run here at that point: its log records are replayed through the ``wrenchplan``
logger, its warnings re-issued (with the issuing module's registry: once per location across
both), its output written, its exception re-raised. Same code, same inputs, so the same bits
as the call in this process.

Forking is only done where it is safe and useful: Linux ``fork``, at least 2 CPUs for this
process, and a single-threaded parent (a Dask worker runs tasks in threads: never forked).
Otherwise, or when the child dies without an answer, the call runs here at ``result()``. The
child dies with its parent (``PR_SET_PDEATHSIG``; it also holds no read end of its pipe), its
exception comes back with the child's traceback as a note, and its log lines are replayed
when ``result()`` is called (after the parent's own lines of the same stretch).
"""

from __future__ import annotations

import io
import logging
import os
import pickle
import sys
import threading
import time
import traceback
import warnings
from typing import Any, Callable, Optional

log = logging.getLogger("wrenchplan")


def can_fork() -> bool:
    """True when forking a helper here is safe (Linux, single-threaded, ``fork`` start method:
    macOS system libraries are not fork-safe, which is why Python spawns there) and useful (at
    least 2 CPUs available to this process)."""
    import multiprocessing

    if not sys.platform.startswith("linux") or threading.active_count() > 1:
        return False
    if "fork" not in multiprocessing.get_all_start_methods():
        return False
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return cpus >= 2 and not multiprocessing.current_process().daemon


class _Records(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.records = []

    def emit(self, record) -> None:
        self.records.append((record.levelno, record.getMessage()))


def _die_with_parent() -> None:
    """Linux: the kernel kills this child when its parent dies (else an orphan whose answer is
    larger than the pipe's buffer would block in its write forever)."""
    try:
        import ctypes
        import signal

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # pragma: no cover - not Linux: the closed read end below remains
        pass


def _child(conn, parent_end, parent_pid: int, fn, args) -> None:
    """In the fork: run ``fn(*args)`` with logs, warnings and output captured; send them."""
    parent_end.close()  # so that a dead parent means a broken pipe here, not a blocked write
    _die_with_parent()
    if os.getppid() != parent_pid:  # the parent died before the line above
        os._exit(1)
    handler = _Records()
    log.handlers = [handler]
    out, err = io.StringIO(), io.StringIO()
    sys.stdout, sys.stderr = out, err
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # every warning goes back; the parent's filters decide
        t0 = time.perf_counter()
        try:
            value, exc = fn(*args), None
        except BaseException as e:  # noqa: BLE001 - every failure goes back to the parent
            e.add_note("in the forked helper:\n" + traceback.format_exc().rstrip())  # the child's traceback
            value, exc = None, e
        elapsed = time.perf_counter() - t0
    shown = [(w.message, w.category, w.filename, w.lineno) for w in caught]
    message = {"value": value, "exc": exc, "seconds": elapsed, "logs": handler.records, "warnings": shown,
               "out": out.getvalue(), "err": err.getvalue()}
    try:  # what cannot make the round trip (an exception whose __init__ differs from its args)
        blob = pickle.dumps(message)  # is not sent: the parent then makes the call itself
        pickle.loads(blob)
    except Exception:
        blob = pickle.dumps({"again": True})
    conn.send_bytes(blob)
    conn.close()


def _rewarn(message, category, filename: str, lineno: int) -> None:
    """Issue a warning recorded in the child as its own code would have here: with the
    registry of the module it came from, so that "once per location" holds across both."""
    module = next((m for m in list(sys.modules.values())
                   if getattr(m, "__file__", None) == filename), None)
    registry = module.__dict__.setdefault("__warningregistry__", {}) if module is not None else None
    warnings.warn_explicit(message, category, filename, lineno,
                           module=module.__name__ if module is not None else None, registry=registry)


class Beside:
    """A call started by :func:`beside`; :meth:`result` waits for it."""

    def __init__(self, fn: Callable, args: tuple, fork: bool) -> None:
        self.fn, self.args, self.proc, self.conn = fn, args, None, None
        #: wall time of the call itself [s] (in the child, or here)
        self.seconds = 0.0
        if fork:
            import multiprocessing

            ctx = multiprocessing.get_context("fork")
            child_end = None
            try:
                self.conn, child_end = ctx.Pipe(duplex=False)
                self.proc = ctx.Process(target=_child, args=(child_end, self.conn, os.getpid(), fn, args),
                                        daemon=True)
                self.proc.start()
            except OSError as exc:  # no fork or no pipe (memory, process or file limits): the call runs here
                log.debug("fork failed (%s); the call runs here", exc)
                self.proc = None
                if self.conn is not None:
                    self.conn.close()
            finally:
                if child_end is not None:
                    child_end.close()

    @property
    def forked(self) -> bool:
        return self.proc is not None

    def result(self) -> Any:
        """The call's value (its exception re-raised), replaying its logs and warnings here."""
        if self.proc is None:
            t0 = time.perf_counter()
            try:
                return self.fn(*self.args)
            finally:
                self.seconds = time.perf_counter() - t0
        try:
            message = pickle.loads(self.conn.recv_bytes())
        except (EOFError, OSError):  # the child died without an answer: run it here
            proc = self.proc
            self.cancel()
            log.debug("the forked helper gave no answer (exit code %s); running it here", proc.exitcode)
            return self.result()
        self.proc.join(timeout=5.0)  # it has answered and is exiting
        self.cancel()
        if message.get("again"):  # its outcome could not be sent back: make the call here
            log.debug("the forked helper's outcome could not be sent back; running it here")
            return self.result()
        for level, text in message["logs"]:
            log.log(level, "%s", text)
        for msg, category, filename, lineno in message["warnings"]:
            _rewarn(msg, category, filename, lineno)
        sys.stdout.write(message["out"])
        sys.stderr.write(message["err"])
        self.seconds = message["seconds"]
        if message["exc"] is not None:
            raise message["exc"]
        return message["value"]

    def cancel(self) -> None:
        """Stop and reap the child (if any); idempotent."""
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join()
            self.conn.close()
            self.proc = None


def beside(fn: Callable, *args, fork: Optional[bool] = None) -> Beside:
    """Start ``fn(*args)`` in a forked child (``fork=None``: when :func:`can_fork`), else
    defer it to :meth:`Beside.result`. An outcome that does not survive pickling (a result, or an
    exception whose ``__init__`` does not take its own ``args``) makes :meth:`Beside.result` call
    ``fn`` here instead, as does a child that dies."""
    return Beside(fn, args, can_fork() if fork is None else fork)
