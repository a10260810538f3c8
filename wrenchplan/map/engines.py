"""Where the points of a map run: a local process pool or a dask.distributed cluster.

Both engines expose the same four calls (``capacity``, ``submit``, ``wait``, ``close``) and
are driven by the same loop (:func:`run_points`), so the local and the distributed map are
one code path. No home-made scheduler: the local engine is
:class:`concurrent.futures.ProcessPoolExecutor`, the distributed one a
:class:`distributed.Client` (``client.submit(..., retries=2, pure=False)``).

A dead worker: the process pool raises ``BrokenProcessPool`` for every pending future;
the pool is recreated and the unfinished points resubmitted (a point whose worker died
``MAX_CRASHES`` times becomes status ``error``). Dask retries a point whose worker died
twice itself; after that (``KilledWorker``) the point is ``error``.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import time
from collections import Counter, deque
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Iterable, Optional

from .point import init_worker, solve_point

MAX_CRASHES = 3
CONNECT_TIMEOUT = "20s"


class LocalEngine:
    """``--workers N`` processes on this machine (default: the CPU count)."""

    name = "local"

    def __init__(self, workers: Optional[int] = None) -> None:
        self.workers = max(1, int(workers or os.cpu_count() or 1))
        self.restarts = 0
        self._pool = self._new_pool()

    def _new_pool(self) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(max_workers=self.workers, initializer=init_worker, initargs=(os.getpid(),))

    @property
    def capacity(self) -> int:
        return self.workers

    def submit(self, job: dict):
        return self._pool.submit(solve_point, job)

    def wait(self, futures: Iterable):
        return cf.wait(list(futures), return_when=cf.FIRST_COMPLETED).done

    def lost(self, exc: BaseException) -> bool:
        """Is ``exc`` the loss of a worker (every pending point to be resubmitted)?"""
        return isinstance(exc, BrokenProcessPool)

    def restart(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = self._new_pool()
        self.restarts += 1

    def close(self, cancel: bool = False) -> None:
        if cancel:  # Ctrl-C: stop the running solves too
            procs = list((getattr(self._pool, "_processes", None) or {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                if p.is_alive():
                    p.terminate()
            for p in procs:
                p.join(5)
        else:
            self._pool.shutdown(wait=True)


class DaskEngine:
    """``--scheduler ADDRESS``: submit the points to an existing dask.distributed cluster."""

    name = "dask"

    def __init__(self, address: str) -> None:
        from distributed import Client

        from ..errors import InputError

        self.address = address
        try:
            self.client = Client(address, set_as_default=False, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot connect to the Dask scheduler at '{address}' ({type(exc).__name__}: {exc})",
                             key="--scheduler") from None
        self.restarts = 0
        self._capacity, self._asked = 1, 0.0

    @property
    def capacity(self) -> int:
        """Twice the cluster's worker threads (asked again every 5 s: workers come and go)."""
        now = time.monotonic()
        if now - self._asked > 5.0:
            self._capacity = max(1, 2 * sum(self.client.nthreads().values()))
            self._asked = now
        return self._capacity

    def submit(self, job: dict):
        return self.client.submit(solve_point, job, retries=2, pure=False,
                                  key=f"wrenchplan-point-{job['index']}-{os.urandom(4).hex()}")

    def wait(self, futures: Iterable):
        from distributed import wait

        with self.client.as_current():
            return wait(list(futures), return_when="FIRST_COMPLETED").done

    def lost(self, exc: BaseException) -> bool:
        return False  # dask already retried; what remains is this point's failure

    def restart(self) -> None:  # pragma: no cover - never needed: lost() is False
        pass

    def close(self, cancel: bool = False) -> None:
        self.client.close()


def make_engine(workers: Optional[int] = None, scheduler: Optional[str] = None):
    return DaskEngine(scheduler) if scheduler else LocalEngine(workers)


def run_points(engine, todo: Iterable[int], make_job: Callable[[int], dict], on_result: Callable[[dict], None],
               parent: Optional[Callable[[int], Optional[int]]] = None) -> None:
    """Solve the points ``todo`` on ``engine``; ``on_result(record)`` as each completes.

    With ``parent`` (warm starts), a point is submitted only once its parent is done, so
    it can start from the parent's ``q*`` (``make_job`` reads it). A ``KeyboardInterrupt``
    propagates (the caller closes the engine and writes what is done)."""
    todo = list(todo)
    waiting = set(todo)
    children: dict = {}
    ready = deque()
    for i in todo:
        p = parent(i) if parent else None
        if p is not None and p in waiting:
            children.setdefault(p, []).append(i)
        else:
            ready.append(i)
    inflight: dict = {}
    crashes: Counter = Counter()

    def finish(i: int, record: dict) -> None:
        waiting.discard(i)
        on_result(record)
        ready.extend(children.pop(i, ()))

    while ready or inflight:
        while ready and len(inflight) < engine.capacity:
            i = ready.popleft()
            inflight[engine.submit(make_job(i))] = i
        for fut in engine.wait(list(inflight)):
            if fut not in inflight:
                continue  # already requeued after a lost worker
            i = inflight.pop(fut)
            try:
                record = fut.result()
            except BaseException as exc:  # noqa: BLE001 - sorted below
                if isinstance(exc, KeyboardInterrupt):
                    raise
                if engine.lost(exc):
                    lost = [i]
                    for other, j in list(inflight.items()):  # keep what finished before the loss
                        if other.done() and other.exception() is None:
                            finish(j, other.result())
                        else:
                            lost.append(j)
                    inflight.clear()
                    engine.restart()
                    for j in lost:
                        crashes[j] += 1
                    requeue = [j for j in lost if crashes[j] < MAX_CRASHES]
                    for j in lost:
                        if crashes[j] >= MAX_CRASHES:
                            finish(j, {"index": j, "status": "error",
                                       "message": f"worker process died {crashes[j]} times on this point"})
                    ready.extendleft(reversed(sorted(requeue)))
                    break
                record = {"index": i, "status": "error", "message": f"{type(exc).__name__}: {exc}"}
            finish(i, record)
