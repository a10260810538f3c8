"""What the reference plans survive: solve, verify --simulate and collision-check every shipped
reference task (the README table "What the reference plans survive").

    python bench/bench_reference_plans.py [--tasks bilateral_I,friction_II] [--out /tmp/refplans]

For each task: `wrenchplan solve` (library calls, the same as the CLI), `verify` with the
default closed-loop simulation, and the plan's collision check. Writes
bench/results/reference_plans.{json,md} and prints the markdown table.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import wrenchplan.api as wp  # noqa: E402
from _common import RESULTS, provenance, publish  # noqa: E402

TASKS = ("bilateral_I", "bilateral_II", "bilateral_III", "friction_I", "friction_II", "friction_III",
         "extra/pipe_grasp_6d", "extra/baxter_wall")


def one(name: str, out: Path) -> dict:
    task, model = wp.load_task(ROOT / "tasks" / f"{name}.yaml")
    t0 = time.perf_counter()
    plan = wp.solve(task, model)
    solve_s = time.perf_counter() - t0
    folder = out / name.replace("/", "_")
    wp.write_solution(plan, folder, overwrite=True, formats=("ply",))
    t0 = time.perf_counter()
    res = wp.verify(folder, simulate=True)
    verify_s = time.perf_counter() - t0
    v = res.verdict
    nl, dyn, cl = v.nonlinear or {}, v.dynamic or {}, plan.verdict.clearance or {}
    return {
        "task": name, "solve_s": solve_s, "verify_s": verify_s, "rounds": plan.evaluations["rounds"],
        "linear_status": plan.verdict.status, "linear_min_slack": plan.verdict.min_slack,
        "linear_unit": plan.verdict.binding["unit"], "binding": plan.verdict.binding["constraint"],
        "nonlinear_min_slack": nl.get("min_slack"), "nonlinear_unit": nl.get("unit"),
        "rms_error": dyn.get("rms_error"), "rms_error_units": dyn.get("rms_error_units"),
        "peak_torque_utilization": dyn.get("peak_torque_utilization"), "max_slip_mm": dyn.get("max_slip_mm"),
        "contact_slack_loss": dyn.get("contact_slack_loss"),
        "clearance_mm": None if cl.get("min_distance") is None else 1e3 * cl["min_distance"],
        "clearance_pair": cl.get("pair"), "motion_clearance_mm": None if dyn.get("min_clearance") is None
        else 1e3 * dyn["min_clearance"],
        "unoptimized_status": plan.unoptimized.verdict.status, "unoptimized_min_slack": plan.unoptimized.verdict.min_slack,
        "status": v.status,
    }


def fmt(x, d=2):
    return "-" if x is None else f"{x:.{d}f}"


def table(rows) -> str:
    lines = ["| task | linear min slack | nonlinear min slack | RMS tool error | peak torque use | slip [mm] | "
             "clearance plan / motion [mm] | unoptimised | solve [s] | verdict |", "|" + "---|" * 10]
    for r in rows:
        rms = " / ".join(fmt(x) for x in (r["rms_error"] or []))
        units = sorted(set(r["rms_error_units"] or []))
        lines.append(
            f"| {r['task']} | {fmt(r['linear_min_slack'], 3)} {r['linear_unit']} | {fmt(r['nonlinear_min_slack'], 3)} "
            f"{r['nonlinear_unit'] or ''} | {rms} {'/'.join(units)} | {fmt(r['peak_torque_utilization'])} | "
            f"{fmt(r['max_slip_mm'])} | {fmt(r['clearance_mm'], 0)} / {fmt(r['motion_clearance_mm'], 0)} | "
            f"{r['unoptimized_status']} ({fmt(r['unoptimized_min_slack'], 2)}) | {fmt(r['solve_s'], 1)} | {r['status']} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", default=",".join(TASKS))
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="refplans-"))
    prov = provenance()
    load0 = os.getloadavg()
    rows = []
    for name in args.tasks.split(","):
        rows.append(one(name, out))
        print(f"{name}: {rows[-1]['status']} (linear {rows[-1]['linear_min_slack']:.3f} {rows[-1]['linear_unit']}, "
              f"solve {rows[-1]['solve_s']:.1f} s)", file=sys.stderr, flush=True)
    prov["load_average"] = [load0, os.getloadavg()]
    md = ("## Reference plans: solve, verify --simulate, clearance (`bench/bench_reference_plans.py`)\n\n"
          f"commit {prov['git_head'][:10]}, load average {load0[0]:.2f} -> {os.getloadavg()[0]:.2f}\n\n" + table(rows) + "\n")
    path = RESULTS / "reference_plans.json"
    path.write_text(json.dumps({"provenance": prov, "rows": rows}, indent=1, default=float))
    publish(path, md)


if __name__ == "__main__":
    main()
