"""Benchmark of issue 3: ``solve`` time per reference task, stages separately.

For every task in ``tasks/`` (or ``--tasks``), ``--repeats`` runs (default 5) of
:func:`wrenchplan.solve.solve_task` in this process, after reading the task and the model
(not timed; reading is reported once). Per stage (``Plan.timings``: ik, config, stiffness,
check, unoptimized, total) the median and the range over the runs; the wall time of the
whole call; verdict, min slack and binding constraint of the optimised and unoptimised
states; evaluations. The solve is deterministic, so the runs must agree on the verdict and
the slack (checked and reported as ``deterministic``).

Thesis Tables 3.2/3.3: 19-127 s per task. Goal (issue 3): every task < 1 s on this 2-core
machine.

Usage::

    python bench/bench_solve.py [--repeats 5] [--tasks bilateral_I,friction_II]
    nohup python bench/bench_solve.py > bench/results/solve.log 2>&1 &

Writes ``bench/results/solve.json`` (rewritten after every task, so a partial run leaves
the tasks finished so far) and prints a markdown summary.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from wrenchplan.check import load_task_and_model
from wrenchplan.solve import solve_task

from _common import RESULTS, ROOT, provenance, publish  # noqa: E402


STAGES = ("ik", "config", "stiffness", "check", "unoptimized", "total")


def one_run(task, model) -> dict:
    t0 = time.perf_counter()
    plan = solve_task(task, model)
    wall = time.perf_counter() - t0
    opt, unopt = plan.verdict, plan.unoptimized.verdict
    return {
        "wall_s": wall,
        "timings": dict(plan.timings),
        "verdict": opt.status,
        "feasible": opt.accepted,
        "min_slack": opt.min_slack,
        "binding": opt.binding,
        "unoptimized_verdict": unopt.status,
        "unoptimized_feasible": unopt.accepted,
        "unoptimized_min_slack": unopt.min_slack,
        "evaluations": plan.evaluations,
        "stiffness_violation": plan.stiffness.max_violation,
        "config_success": bool(plan.config.success),
        "K_a_diag": np.diag(plan.stiffness.K_a).tolist(),
    }


def bench_task(path: Path, repeats: int) -> dict:
    t0 = time.perf_counter()
    task, model = load_task_and_model(path)
    load_s = time.perf_counter() - t0
    runs = []
    for r in range(repeats):
        run = one_run(task, model)
        runs.append(run)
        stages = ", ".join(f"{k} {run['timings'][k]:.2f}" for k in STAGES[:-1])
        print(f"{task.name}: run {r + 1}/{repeats}: {run['wall_s']:.2f} s, "
              f"{'feasible' if run['feasible'] else 'INFEASIBLE'}, min slack {run['min_slack']:.4g} ({stages})",
              file=sys.stderr, flush=True)
    stages = {}
    for k in STAGES:
        v = [r["timings"][k] for r in runs]
        stages[k] = {"median_s": statistics.median(v), "min_s": min(v), "max_s": max(v)}
    wall = [r["wall_s"] for r in runs]
    first = runs[0]
    deterministic = all(r["feasible"] == first["feasible"] and r["min_slack"] == first["min_slack"]
                        and r["evaluations"] == first["evaluations"] for r in runs)
    return {
        "task": task.name, "file": str(path.relative_to(ROOT)), "robot": model.spec.name,
        "contact": task.contact.type, "vertices": int(len(task.wrench_set.vertices)),
        "load_s": load_s, "repeats": repeats,
        "stages": stages,
        "wall": {"median_s": statistics.median(wall), "min_s": min(wall), "max_s": max(wall)},
        "feasible": first["feasible"], "min_slack": first["min_slack"], "binding": first["binding"],
        "unoptimized_feasible": first["unoptimized_feasible"], "unoptimized_min_slack": first["unoptimized_min_slack"],
        "evaluations": first["evaluations"], "stiffness_violation": first["stiffness_violation"],
        "config_success": first["config_success"], "K_a_diag": first["K_a_diag"],
        "deterministic": deterministic,
        "under_1s": statistics.median(wall) < 1.0,
        "runs": runs,
    }


def summary_markdown(res: dict) -> str:
    lines = [
        "### solve: time per reference task",
        "",
        f"Median of {res['repeats']} runs of `solve_task` per task (min-max of the total in brackets), "
        f"{res['cpus']} CPUs, load average {res['loadavg_start'][0]:.2f} at start, {res['loadavg_end'][0]:.2f} at end. "
        "Thesis: 19-127 s per task. Goal: < 1 s.",
        "",
        "| task | contact | ik [s] | config [s] | stiffness [s] | check [s] | unoptimized [s] | total [s] | evaluations (config / stiffness / rounds) "
        "| verdict | min slack | binding | unoptimized | < 1 s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t in res["tasks"]:
        s = t["stages"]
        e = t["evaluations"]
        b = t["binding"]
        lines.append(
            f"| {t['task']} | {t['contact']} | {s['ik']['median_s']:.2f} | {s['config']['median_s']:.2f} | {s['stiffness']['median_s']:.2f} "
            f"| {s['check']['median_s']:.3f} | {s['unoptimized']['median_s']:.2f} "
            f"| {s['total']['median_s']:.2f} ({s['total']['min_s']:.2f}-{s['total']['max_s']:.2f}) "
            f"| {e['config']} / {e['stiffness']} / {e['rounds']} | {'feasible' if t['feasible'] else 'INFEASIBLE'} "
            f"| {t['min_slack']:.3f} {b['unit']} | {b['constraint']} (vertex {b['vertex']}) "
            f"| {'feasible' if t['unoptimized_feasible'] else 'infeasible'} ({t['unoptimized_min_slack']:.3f}) | {'yes' if t['under_1s'] else 'no'} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="solve time per reference task")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tasks", default="", help="comma list of task names (default: every tasks/*.yaml)")
    ap.add_argument("--out", default=str(RESULTS / "solve.json"))
    args = ap.parse_args(argv)
    if args.tasks:
        paths = [ROOT / "tasks" / f"{n.strip()}.yaml" for n in args.tasks.split(",") if n.strip()]
    else:
        paths = sorted((ROOT / "tasks").glob("*.yaml"))
    for p in paths:
        if not p.is_file():
            ap.error(f"no task file {p}")
    res = {"provenance": provenance(), "benchmark": "solve", "python": platform.python_version(), "cpus": os.cpu_count(),
           "repeats": args.repeats, "loadavg_start": os.getloadavg(), "tasks": []}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    for p in paths:
        res["tasks"].append(bench_task(p, args.repeats))
        res["loadavg_end"] = os.getloadavg()
        out.write_text(json.dumps(res, indent=1, default=float))
    return publish(out, summary_markdown(res))


if __name__ == "__main__":
    sys.exit(main())
