"""Real-time factor of the closed-loop simulation (``wrenchplan verify --simulate``).

Simulated seconds per wall-clock second for the dual-Panda robot at a 1 ms step: the whole
loop (forward kinematics, support stick/slip contact, task wall, controller (3.9)+(3.30),
pinocchio ABA, semi-implicit Euler), driven along the plan's vertex tour and drilling
ramp (3-row or 6-row support and task alike). Goal (issue 5): at least 10x faster than
real time.

    python bench/bench_simulation.py                  # solves tasks/friction_II.yaml first
    python bench/bench_simulation.py --solution DIR   # an existing `wrenchplan solve` folder

Writes ``bench/results/simulation.json`` and prints a line for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from wrenchplan.io.plan_file import load_plan  # noqa: E402
from wrenchplan.io.results import jsonable  # noqa: E402
from wrenchplan.io.solution_file import write_plan  # noqa: E402
from wrenchplan.api import solve_file  # noqa: E402
from wrenchplan.verification.plan import VerifyPlan  # noqa: E402
from wrenchplan.verification.run import SimulationOptions, simulate_plan  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solution", type=Path, help="solution folder (default: solve tasks/friction_II.yaml)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs (the median is reported)")
    ap.add_argument("--dt", type=float, default=1e-3, help="step [s]")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "simulation.json")
    args = ap.parse_args(argv)
    folder = args.solution
    if folder is None:
        folder = Path(tempfile.mkdtemp(prefix="wrenchplan-bench-")) / "friction_II"
        folder.mkdir()
        print("solving tasks/friction_II.yaml ...", file=sys.stderr)
        write_plan(solve_file(ROOT / "tasks" / "friction_II.yaml"), folder, ["ply"])
    plan = VerifyPlan.from_stored(load_plan(folder))
    options = SimulationOptions(dt=args.dt)
    simulate_plan(plan, SimulationOptions(dt=args.dt, drilling=False, ramp=0.1, hold=0.05))  # warm-up
    runs = []
    for _ in range(max(args.repeat, 1)):
        c0 = time.process_time()
        res = simulate_plan(plan, options)
        cpu = time.process_time() - c0
        s = res.summary
        runs.append({"simulated_s": s.simulated_time, "wall_s": s.wall_time, "real_time_factor": s.real_time_factor,
                     "cpu_s": cpu, "cpu_real_time_factor": s.simulated_time / cpu,
                     "steps": int(round(s.simulated_time / args.dt)), "passed": s.passed})
    rtf = statistics.median(r["real_time_factor"] for r in runs)
    cpu_rtf = statistics.median(r["cpu_real_time_factor"] for r in runs)
    us_per_step = 1e6 * statistics.median(r["wall_s"] / r["steps"] for r in runs)
    result = {
        "benchmark": "closed-loop simulation real-time factor",
        "robot": plan.model.spec.name, "task": plan.task.name, "n_dof": plan.model.nv,
        "contact": plan.task.contact.type, "contact_rows": plan.task.contact.rows, "task_rows": plan.task.task_rows,
        "dt": args.dt, "integrator": "semi-implicit Euler + pinocchio ABA",
        "real_time_factor_median": rtf, "cpu_real_time_factor_median": cpu_rtf, "us_per_step_median": us_per_step,
        "load_average": os.getloadavg(), "goal": ">= 10x", "meets_goal": rtf >= 10.0,
        "runs": runs,
        "machine": {"platform": platform.platform(), "python": platform.python_version(),
                    "pinocchio": pin.__version__, "cpus": os.cpu_count()},
        "when": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(jsonable(result), indent=2) + "\n", encoding="utf-8")
    print(f"| simulation (verify --simulate) | {plan.model.spec.name}, {plan.task.name}, dt {args.dt * 1e3:g} ms, "
          f"{runs[0]['simulated_s']:.1f} s simulated | {rtf:.1f}x real time ({us_per_step:.0f} us/step, "
          f"median of {len(runs)}; {cpu_rtf:.1f}x per CPU second) | goal >= 10x: {'met' if rtf >= 10 else 'NOT met'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
