"""Benchmark of issue 12: cost of one clearance evaluation, capsules vs collision meshes.

The dual Panda (18 collision meshes, SRDF-disabled pairs removed) between its support wall
(half-space at x = -0.7 m) and a task wall (x = 0.85 m); each plan's report uses its own task's walls (the task plane through
``task.position``, normal +x). Per evaluation, interleaved over
the same configurations (A, B, C, ... repeated, so load changes hit all):

* ``capsules``: :meth:`CollisionModel.capsule_distances` (fitted capsules, coal, every pair)
* ``rows``: :meth:`CollisionModel.clearance_rows` (capsules + aggregation: the COBYLA rows)
* ``repulsion``: :meth:`CollisionModel.repulsion_terms` at clearance 0.02 m (IK step)
* ``hulls``: :meth:`CollisionModel.hull_distances` (convex hulls of the meshes, GJK/EPA)
* ``meshes``: :meth:`CollisionModel.mesh_distances` (BVH meshes; hull depth when touching)

Configurations: ``--samples`` seeded random ones in the middle 80 % of the limits, plus the
``q`` (and unoptimised ``q``) of every ``solution.json`` under ``--plans`` DIRS, whose mesh
reports (closest pair, penetrations) are listed too.

Usage::

    python bench/bench_collision.py [--samples 20] [--repeats 5] [--plans /tmp/h12/bilateral_II ...]

Writes ``bench/results/collision.json`` and ``collision.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS, ROOT, provenance, publish  # noqa: E402

from wrenchplan.collision import CollisionModel  # noqa: E402
from wrenchplan.environment import Environment, HalfSpace  # noqa: E402
from wrenchplan.io.environment_file import read_srdf_disabled_pairs  # noqa: E402
from wrenchplan.io.robot_file import example_robot_data_share, read_robot_spec  # noqa: E402
from wrenchplan.io.task_file import read_task  # noqa: E402
from wrenchplan.model import RobotModel  # noqa: E402

SRDF = "example-robot-data/robots/panda_description/srdf/panda.srdf"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--plans", nargs="*", default=[])
    args = ap.parse_args()
    robot = RobotModel(read_robot_spec(ROOT / "robots" / "dual_panda.yaml"))
    pairs = read_srdf_disabled_pairs(example_robot_data_share() / SRDF, ("left_", "right_"))
    env = Environment(HalfSpace([-0.7, 0, 1.5], [-1, 0, 0], "support"), HalfSpace([0.85, -0.05, 1.6], [1, 0, 0], "task"))
    t0 = time.perf_counter()
    cm = CollisionModel.from_robot(robot, env, disabled_pairs=pairs)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    CollisionModel.from_robot(robot, env, disabled_pairs=pairs)
    rebuild = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    lo, hi = robot.q_lower, robot.q_upper
    qs = [rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)) for _ in range(args.samples)]
    plans = []
    for d in args.plans:
        sol = json.loads((Path(d) / "solution.json").read_text())
        for label, q in (("optimised", sol["q"]), ("unoptimised", sol["unoptimized"]["q"])):
            plans.append((sol.get("task_name", Path(d).name), label, np.array(q)))
    qs += [q for _, _, q in plans]
    ops = {
        "capsules": lambda q: cm.capsule_distances(q),
        "rows": lambda q: cm.clearance_rows(q, 0.02),
        "repulsion": lambda q: cm.repulsion_terms(q, 0.02, 2e4),
        "hulls": lambda q: cm.hull_distances(q),
        "meshes": lambda q: cm.mesh_distances(q),
    }
    times = {k: [] for k in ops}
    order = list(ops)
    for k in range(args.repeats):
        for name in order[k % len(order):] + order[:k % len(order)]:  # rotate the order
            f = ops[name]
            t = time.perf_counter()
            for q in qs:
                f(q)
            times[name].append((time.perf_counter() - t) / len(qs))
    med = {k: float(np.median(v)) for k, v in times.items()}
    worst = 0.0
    for q in qs:
        worst = max(worst, float(np.max(cm.capsule_distances(q) - cm.mesh_distances(q))))
    reports = []
    for task, label, q in plans:  # each plan against its own walls: support plane, task plane at task.position
        spec = read_task(ROOT / "tasks" / f"{task}.yaml")
        walls = Environment(HalfSpace(spec.surface.point, spec.surface.normal, "support"), HalfSpace(spec.position, [1, 0, 0], "task"))
        r = CollisionModel.from_robot(robot, walls, disabled_pairs=pairs).mesh_report(q)
        reports.append({"task": task, "state": label, **r.to_dict()})
    out = RESULTS / "collision.json"
    result = {"provenance": provenance(), "cpus": os.cpu_count(), "load_average": os.getloadavg(),
              "pairs": len(cm.pairs), "pairs_by_kind": {k: len(v) for k, v in cm._kind_idx.items()},
              "geometries": cm.n_robot, "configurations": len(qs), "repeats": args.repeats,
              "build_s": build, "rebuild_s_cached_fits": rebuild, "median_s_per_evaluation": med,
              "max_capsule_minus_mesh_m": worst, "plans": reports}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1))
    md = ["## Issue 12: cost of a clearance evaluation (`bench/bench_collision.py`)", "",
          f"dual Panda, {cm.n_robot} collision meshes, {len(cm.pairs)} checked pairs "
          f"({', '.join(f'{k} {len(v)}' for k, v in cm._kind_idx.items())}); {len(qs)} configurations x {args.repeats} "
          f"repeats, median; {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}. Model build {build:.2f} s "
          f"(capsule fits), {rebuild:.2f} s with the fits cached.", "",
          "| evaluation | ms per configuration | ratio to capsules |", "|---|---|---|"]
    for k, v in med.items():
        md.append(f"| {k} | {1e3 * v:.3f} | {v / med['capsules']:.1f} |")
    md += ["", f"Capsule distance minus mesh distance, max over all pairs and configurations: {1e3 * worst:.3f} mm "
           "(<= 0: the capsules contain the meshes)."]
    if reports:
        md += ["", "| task | state | closest pair (may not touch) | distance [mm] | collisions (deepest first) |", "|---|---|---|---|---|"]
        for r in reports:
            cols = "; ".join(f"{c['pair'][0]} / {c['pair'][1]} {1e3 * c['distance']:.0f}" for c in r["collisions"][:4])
            md.append(f"| {r['task']} | {r['state']} | {r['pair'][0]} / {r['pair'][1]} ({r['kind']}) | "
                      f"{1e3 * r['min_distance']:.1f} | {cols or 'none'} |")
    return publish(out, "\n".join(md))


if __name__ == "__main__":
    raise SystemExit(main())
