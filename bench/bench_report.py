"""Benchmark: ``wrenchplan report`` with its polytope and vertex figures drawn in a forked child
beside the others (``beside(..., fork=True)``) against one process (``fork=False``), alternating
in one process on the same stored plan, so that both see the same load: the ratio is the
same-run speed-up. Also checks that both give the same files to the byte.

Usage::

    python bench/bench_report.py [--repeats 3] [--tasks friction_II,bilateral_III]

Each task is solved once into a temporary folder first (not timed). Writes
``bench/results/report.json`` and ``report.md``.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from _common import ROOT, per_task_main, side_by_side_markdown  # noqa: E402

sys.path.insert(0, str(ROOT))
TASKS = ("friction_II", "bilateral_III")


def bench_task(name: str, repeats: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench_report_") as tmp:
        return _bench_task(name, repeats, Path(tmp))


def _bench_task(name: str, repeats: int, tmp: Path) -> dict:
    import wrenchplan.report.build as build
    from wrenchplan.api import solve_file
    from wrenchplan.beside import beside
    from wrenchplan.io.plan_file import load_plan
    from wrenchplan.io.solution_file import write_plan

    folder = tmp / name.replace("/", "_")
    folder.mkdir(parents=True)
    write_plan(solve_file(ROOT / "tasks" / f"{name}.yaml"), folder, ("ply",))
    stored = load_plan(folder)
    walls = {False: [], True: []}
    ref, same = None, True
    real = build.beside
    try:
        for _ in range(repeats):
            for fork in (False, True):
                build.beside = lambda fn, *args, fork=fork: beside(fn, *args, fork=fork)
                t0 = time.perf_counter()
                files = build.make_report(stored)
                walls[fork].append(time.perf_counter() - t0)
                ref = ref or files
                same = same and sorted(ref) == sorted(files) and all(ref[k] == files[k] for k in ref)
    finally:
        build.beside = real
    seq, par = statistics.median(walls[False]), statistics.median(walls[True])
    return {"task": name, "one_process_s": seq, "forked_s": par, "speedup": seq / par, "same_files": same,
            "files": len(ref), "walls": {"one_process": walls[False], "forked": walls[True]}}


def summary_markdown(res: dict) -> str:
    return side_by_side_markdown(res, "report: polytope and vertex figures forked vs one process",
                                 "`make_report` on a stored plan (re-analysis, meshes, 11 figures, HTML, Markdown, glTF).",
                                 ("files",), "same files to the byte",
                                 lambda t: (str(t["files"]), "yes" if t["same_files"] else "NO"))


def main(argv=None) -> int:
    return per_task_main("report", __doc__, TASKS, 3, bench_task, summary_markdown, argv)


if __name__ == "__main__":
    sys.exit(main())
