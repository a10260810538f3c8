"""Cost of the clearance constraints (issue 12) per evaluation and per task, side by side.

    python bench/bench_clearance_cost.py [--repeats 2] [--tasks bilateral_I,friction_II]

Each reference task is solved with its environment (IK repulsion, clearance rows in (3.33),
the mesh check of both states) and without it (``task.environment = None``: the pipeline of
before issue 12), interleaved, in one run. Reported: median ``solve_task`` time, evaluations
of (3.33), time per (3.33) evaluation, the verdicts and the plans' mesh clearance. Writes
bench/results/clearance_cost.{json,md}.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import wrenchplan.api as wp  # noqa: E402
from _common import RESULTS, provenance, publish  # noqa: E402
from wrenchplan.collision.clearance import clearance_summary  # noqa: E402

TASKS = ("bilateral_I", "bilateral_II", "bilateral_III", "friction_I", "friction_II", "friction_III")


def run(task, model) -> dict:
    t0 = time.perf_counter()
    plan = wp.solve(task, model)
    wall = time.perf_counter() - t0
    evals = plan.evaluations["config"]
    cl = clearance_summary(model, task, plan.config.q) if task.environment is not None else None
    return {"wall_s": wall, "config_s": plan.timings["config"], "config_evaluations": evals,
            "us_per_config_eval": 1e6 * plan.timings["config"] / max(evals, 1), "rounds": plan.evaluations["rounds"],
            "status": plan.verdict.status, "min_slack": plan.verdict.min_slack,
            "clearance_mm": None if cl is None or cl.get("min_distance") is None else 1e3 * cl["min_distance"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--tasks", default=",".join(TASKS))
    args = ap.parse_args()
    load0 = os.getloadavg()
    rows = []
    for name in args.tasks.split(","):
        task, model = wp.load_task(ROOT / "tasks" / f"{name}.yaml")
        bare = replace(task, environment=None)
        wp.solve(task, model)  # warm-up: builds and caches the collision model (capsule fit) once per process
        runs = {"with": [], "without": []}
        for _ in range(args.repeats):
            runs["with"].append(run(task, model))
            runs["without"].append(run(bare, model))
        med = {k: {f: statistics.median(r[f] for r in v) for f in ("wall_s", "config_s", "us_per_config_eval",
                                                                   "config_evaluations")} for k, v in runs.items()}
        rows.append({"task": name, "runs": runs, "median": med})
        print(f"{name}: with {med['with']['wall_s']:.2f} s, without {med['without']['wall_s']:.2f} s", file=sys.stderr)
    load1 = os.getloadavg()
    lines = ["## Cost of the clearance constraints (`bench/bench_clearance_cost.py`)", "",
             f"Median of {args.repeats} interleaved runs per task, load average {load0[0]:.2f} -> {load1[0]:.2f}; "
             "'with': IK repulsion, clearance rows in (3.33), mesh check of both states; 'without': the same task with "
             "no environment. The collision model is built once per process (capsule fit) before timing.", "",
             "| task | solve with / without [s] | ratio | (3.33) evaluations with / without | us per (3.33) evaluation "
             "with / without | verdict with / without | plan clearance [mm] |", "|" + "---|" * 7]
    for r in rows:
        w, o = r["median"]["with"], r["median"]["without"]
        rw, ro = r["runs"]["with"][0], r["runs"]["without"][0]
        clear = "-" if rw["clearance_mm"] is None else f"{rw['clearance_mm']:.0f}"
        lines.append(f"| {r['task']} | {w['wall_s']:.2f} / {o['wall_s']:.2f} | {w['wall_s'] / o['wall_s']:.2f} | "
                     f"{w['config_evaluations']:.0f} / {o['config_evaluations']:.0f} | {w['us_per_config_eval']:.0f} / "
                     f"{o['us_per_config_eval']:.0f} | {rw['status']} / {ro['status']} | {clear} |")
    path = RESULTS / "clearance_cost.json"
    path.write_text(json.dumps({"provenance": provenance(), "load": [load0, load1], "rows": rows}, indent=1))
    publish(path, "\n".join(lines))


if __name__ == "__main__":
    main()
