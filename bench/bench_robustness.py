"""Benchmark of issue 11: does the verdict hinge on optimizer noise?

1. Perturbations: every reference task with the task position moved by +/-1 mm along each
   world axis (6 variants) and with ``solver.seed`` 1-4 (4 variants), besides the task
   itself: 11 solves per task. The verdict must never change; the spread of the min slack
   (max - min over the 11 solves) is reported beside the base value.
2. A sweep of the task position along a line (default: friction_II, y from -0.1 to 0.1 m in
   1 cm steps): the verdict pattern, and every *isolated flip* (a verdict that differs from
   both neighbours) counted.

The variants are built with :func:`wrenchplan.io.task_file.task_from_mapping` on the
task's YAML mapping with the one value changed, and solved with ``solve_task`` in this
process (one model per task). Usage::

    python bench/bench_robustness.py [--tasks bilateral_I,...] [--sweep friction_II:y:-0.1:0.1:0.01] [--set solver.coordinates=chart --out bench/results/robustness_chart.json]

Writes ``bench/results/robustness.json`` (after every task) and ``robustness.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from wrenchplan.api import load_task as load_task_and_model
from wrenchplan.errors import UnreachableError
from wrenchplan.io.task_file import task_from_mapping
from wrenchplan.solve.algorithm import solve_task

from _common import RESULTS, ROOT, apply_overrides, provenance, publish  # noqa: E402
from doc_tables import robustness_table  # noqa: E402

REFERENCE = ("bilateral_I", "bilateral_II", "bilateral_III", "friction_I", "friction_II", "friction_III")
AXES = "xyz"


def solve_variant(path: Path, doc: dict, model) -> dict:
    task = task_from_mapping(doc, path)
    t0 = time.perf_counter()
    try:
        plan = solve_task(task, model)
    except UnreachableError as exc:  # no IK solution: no plan either
        return {"feasible": False, "verdict": "unreachable", "min_slack": float("nan"), "unit": "", "binding": str(exc),
                "rounds": 0, "evaluations": {}, "time_s": time.perf_counter() - t0}
    chk = plan.optimized.analysis.check
    return {"feasible": bool(plan.feasible), "verdict": plan.verdict.status, "min_slack": chk.min_slack,
            "unit": chk.binding["unit"], "binding": chk.binding["constraint"], "rounds": len(plan.rounds),
            "evaluations": plan.evaluations, "time_s": time.perf_counter() - t0}


def variants(doc: dict):
    """``(label, mapping)``: the task, +/-1 mm per axis, seeds 1-4."""
    yield "base", doc
    for k, axis in enumerate(AXES):
        for sign in (+1, -1):
            d = json.loads(json.dumps(doc))
            d["task"]["position"][k] = float(d["task"]["position"][k]) + sign * 1e-3
            yield f"{axis}{'+' if sign > 0 else '-'}1mm", d
    for seed in (1, 2, 3, 4):
        d = json.loads(json.dumps(doc))
        d.setdefault("solver", {})["seed"] = seed
        yield f"seed {seed}", d


#: task-file options applied to every variant (``--set``), as ``(dotted key, YAML value)``
OVERRIDES: list = []


def load_doc(path: Path) -> dict:
    """The task's YAML mapping with the ``--set`` options applied."""
    return apply_overrides(yaml.safe_load(path.read_text()), OVERRIDES)


def perturbations(name: str) -> dict:
    path = ROOT / "tasks" / f"{name}.yaml"
    doc = load_doc(path)
    _, model = load_task_and_model(path)
    rows = {}
    for label, d in variants(doc):
        rows[label] = solve_variant(path, d, model)
        r = rows[label]
        print(f"{name} {label}: {r['verdict']} {r['min_slack']:.4g} {r['unit']}, {r['rounds']} round(s), "
              f"{r['time_s']:.2f} s", file=sys.stderr, flush=True)
    slacks = [r["min_slack"] for r in rows.values()]
    verdicts = sorted({r["verdict"] for r in rows.values()})
    return {"task": name, "variants": rows, "verdicts": verdicts, "verdict_stable": len(verdicts) == 1,
            "base_min_slack": rows["base"]["min_slack"], "unit": rows["base"]["unit"],
            "min_slack_min": min(slacks), "min_slack_max": max(slacks), "min_slack_spread": max(slacks) - min(slacks),
            "rounds_max": max(r["rounds"] for r in rows.values())}


def sweep(spec: str) -> dict:
    name, axis, lo, hi, step = spec.split(":")
    k = AXES.index(axis)
    path = ROOT / "tasks" / f"{name}.yaml"
    doc = load_doc(path)
    _, model = load_task_and_model(path)
    values = np.round(np.arange(float(lo), float(hi) + 0.5 * float(step), float(step)), 6)
    rows = []
    for v in values:
        d = json.loads(json.dumps(doc))
        d["task"]["position"][k] = float(v)
        r = solve_variant(path, d, model)
        r[axis] = float(v)
        rows.append(r)
        print(f"sweep {name} {axis}={v:+.3f}: {r['verdict']} {r['min_slack']:.4g}", file=sys.stderr, flush=True)
    ok = [r["feasible"] for r in rows]
    isolated = [rows[i][axis] for i in range(1, len(ok) - 1) if ok[i - 1] != ok[i] and ok[i + 1] != ok[i]]
    return {"task": name, "axis": axis, "values": values.tolist(), "rows": rows,
            "pattern": "".join("F" if f else "x" for f in ok), "isolated_flips": isolated}


def summary_markdown(res: dict) -> str:
    lines = [
        "### robustness: the verdict under 1 mm moves and other seeds"
        + (" (" + ", ".join(f"`{k}: {v}`" for k, v in res.get("options", {}).items()) + ")" if res.get("options") else ""),
        "",
        f"Each reference task solved 11 times: as given, with the task position moved +/-1 mm along x, y, z, and with "
        f"`solver.seed` 1-4. Load average {res['loadavg_start'][0]:.2f} at start, {res['loadavg_end'][0]:.2f} at end.",
        "",
        *robustness_table(res, flips_at=True),  # the docs' table (bench/doc_tables.py)
    ]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="verdict robustness under 1 mm moves, seeds and a position sweep")
    ap.add_argument("--tasks", default=",".join(REFERENCE))
    ap.add_argument("--sweep", default="friction_II:y:-0.1:0.1:0.01", help="task:axis:from:to:step ('' = none)")
    ap.add_argument("--out", default=str(RESULTS / "robustness.json"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="task-file option for every solve, e.g. solver.coordinates=chart (repeatable)")
    args = ap.parse_args(argv)
    OVERRIDES[:] = [tuple(kv.split("=", 1)) for kv in args.set]
    res = {"provenance": provenance(), "benchmark": "robustness", "cpus": os.cpu_count(),
           "loadavg_start": os.getloadavg(), "options": dict(OVERRIDES), "tasks": []}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    for name in [n.strip() for n in args.tasks.split(",") if n.strip()]:
        res["tasks"].append(perturbations(name))
        res["loadavg_end"] = os.getloadavg()
        out.write_text(json.dumps(res, indent=1, default=float))
    if args.sweep:
        res["sweep"] = sweep(args.sweep)
        res["loadavg_end"] = os.getloadavg()
        out.write_text(json.dumps(res, indent=1, default=float))
    return publish(out, summary_markdown(res))


if __name__ == "__main__":
    sys.exit(main())
