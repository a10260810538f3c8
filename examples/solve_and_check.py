"""wrenchplan from Python: solve a reference task, inspect the verdict, re-check a state.

Run from the repository root:  python examples/solve_and_check.py [--out DIR]

What it shows (thesis Chapter 3): Algorithm 1 on the drilling task of Table 3.2 (scenario
III), the one verdict of the plan and its binding constraint, the affine response of the
joint torques to the task force, the wrench polytopes' volumes, and the same state checked
again from the results folder (as a colleague would after receiving it).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

import wrenchplan as wp

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default=str(ROOT / "tasks" / "bilateral_III.yaml"))
    parser.add_argument("--out", default=None, help="results folder (default: a temporary one)")
    args = parser.parse_args()

    task, model = wp.load_task(args.task)
    print(f"task {task.name}: robot {model.spec.name}, {model.nv} joints ({len(model.flex_idx)} elastic), "
          f"{len(task.wrench_set.vertices)} vertices of W_e^d, contact: {task.contact.describe()}")

    plan = wp.solve(task, model)
    v = plan.verdict
    b = v.binding
    print(f"verdict: {v.status}; margin {v.min_slack:.3f} {b['unit']} ({b['constraint']} at vertex {b['vertex']}); "
          f"solve {plan.timings['total']:.1f} s, {plan.evaluations['rounds']} round(s)")
    print("q_f* [rad]:", np.round(plan.config.q[model.flex_idx], 4))
    print("K_a* diagonal [N m/rad]:", np.round(np.diag(plan.stiffness.K_a), 1))

    # the affine response tau_a(f_e) = tau_a* + B_tau (f_e - f_e*) at the farthest vertex
    resp = plan.optimized.analysis.response
    far = task.wrench_set.vertices[np.argmax(np.linalg.norm(task.wrench_set.vertices - resp.f_e0, axis=1))]
    tau = resp.tau_a(far)[0]
    use = np.abs(tau) / model.tau_max
    print(f"at f_e = {np.round(far, 1)} N the most loaded joint is {model.spec.actuated_joints[int(np.argmax(use))]} "
          f"({100 * use.max():.0f} % of its limit)")
    vol = {k: round(p.volume, 1) for k, p in plan.optimized.mesh_polytopes().items()}
    print("polytope volumes [N^3]:", vol)

    out = Path(args.out) if args.out else Path(tempfile.mkdtemp()) / task.name
    wp.write_solution(plan, out, overwrite=True)
    stored = wp.load_plan(out)
    again = wp.check(stored.task, stored.model, stored.state())
    assert again.verdict.status == v.status and abs(again.verdict.min_slack - v.min_slack) < 1e-9
    print(f"results in {out}; re-checked from the folder: {again.verdict.status} "
          f"(margin {again.verdict.min_slack:.3f} {b['unit']}); input changes: {list(stored.input_changes) or 'none'}")


if __name__ == "__main__":
    main()
