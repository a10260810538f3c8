"""Benchmark: the unoptimised state forked beside (3.33)/(3.34) against the same solve in one
process (``solve_task(fork=True)`` vs ``fork=False``), alternating in one process, so that both
see the same load: the ratio is the same-run speed-up. Also checks that both give the same plan
to the bit (optimised and unoptimised ``q``, ``tau_a``, ``f_c``, ``K_a``).

Usage::

    python bench/bench_fork.py [--repeats 5] [--tasks bilateral_I,friction_II]

Writes ``bench/results/fork.json`` and ``fork.md``.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from _common import ROOT, per_task_main, side_by_side_markdown  # noqa: E402

sys.path.insert(0, str(ROOT))
TASKS = ("bilateral_I", "bilateral_II", "bilateral_III", "friction_I", "friction_II", "friction_III",
         "extra/impossible_wrist")
FIELDS = ("q", "tau_a", "f_c", "K_a")


def _states(plan):
    return [getattr(getattr(plan, s).state, f) for s in ("optimized", "unoptimized") for f in FIELDS]


def bench_task(name: str, repeats: int) -> dict:
    from wrenchplan.solve.algorithm import solve_task
    from wrenchplan.api import load_task as load_task_and_model

    task, model = load_task_and_model(ROOT / "tasks" / f"{name}.yaml")
    solve_task(task, model, fork=False)  # model caches built, as in a CLI run after load
    walls = {False: [], True: []}
    ref, same = None, True
    for _ in range(repeats):
        for fork in (False, True):
            t0 = time.perf_counter()
            plan = solve_task(task, model, fork=fork)
            walls[fork].append(time.perf_counter() - t0)
            states = _states(plan)
            ref = ref or states
            same = same and all(np.array_equal(a, b) for a, b in zip(ref, states))
    seq, par = statistics.median(walls[False]), statistics.median(walls[True])
    return {"task": name, "one_process_s": seq, "forked_s": par, "speedup": seq / par, "same_plan": same,
            "unoptimized_s": plan.timings["unoptimized"], "walls": {"one_process": walls[False], "forked": walls[True]}}


def summary_markdown(res: dict) -> str:
    return side_by_side_markdown(res, "solve_task: unoptimised state forked vs in one process", "",
                                 ("unoptimised state [s]",), "same plan to the bit",
                                 lambda t: (f"{t['unoptimized_s']:.2f}", "yes" if t["same_plan"] else "NO"))


def main(argv=None) -> int:
    return per_task_main("fork", __doc__, TASKS, 5, bench_task, summary_markdown, argv)


if __name__ == "__main__":
    sys.exit(main())
