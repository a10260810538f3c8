"""Benchmark of issue 2: wrenchplan's full ``W_e`` computation vs pycapacity's force polytope.

In one run, on one machine, interleaved (A, B, A, B, ...) so that load changes hit both:

(a) wrenchplan for the dual-Panda robot (n = 18: 4 flexible + 14 arm joints, support
    contact) at a fixed state of a reference task: :func:`wrenchplan.solve.check.check_state`,
    i.e. ``K_geo`` (forces fixed in the world), ``Kbar``, both maps ``B_tau``, ``B_c``
    (:func:`compute_stiffness_maps`), the intersection ``W_e^tau``, ``W_e^c``, ``W_e`` with
    vertices (:func:`wrench_polytopes`, qhull) and the vertex inclusion check
    (:func:`check_response`), plus the equilibrium residual and limit checks;
(b) pycapacity's ``force_polytope(J, t_max, t_min, t_bias)`` for ONE fixed-base Panda
    (example-robot-data ``panda.urdf``, fingers locked: 7 arm joints, 3-row position
    Jacobian of ``panda_hand_tcp``, gravity bias) at the right arm's joint values of the state.

The states are obtained at start by :func:`wrenchplan.solve.algorithm.solve_task` (takes ~20 s per
task; ``--state reference`` uses the cheap unoptimised state instead, for development).
The pieces of (a) are also timed separately so it is clear where the time goes.

Usage::

    python bench/bench_polytopes.py [--tasks bilateral_I,friction_II] [--repeats 200]

Writes ``bench/results/polytopes.json`` and prints a markdown summary.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

with warnings.catch_warnings():  # pycapacity imports numpy.matlib
    warnings.simplefilter("ignore")
    from pycapacity.robot import force_polytope

from wrenchplan.statics.analysis import analyze_state, polytopes_of
from wrenchplan.api import load_task as load_task_and_model
from wrenchplan.solve.check import check_state
from wrenchplan.statics.feasibility import check_response
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.io.robot_file import example_robot_data_share
import wrenchplan.statics.polytope as wp_polytope
from scipy.spatial import HalfspaceIntersection

from wrenchplan.statics.polytope import chebyshev_center
from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.statics.wrench_space import (box_halfspaces, clip_box, wrench_polytopes,
                                     mapped_contact_halfspaces, torque_halfspaces)

from _common import RESULTS, ROOT, provenance, publish  # noqa: E402


def panda_fixed_base():
    """example-robot-data's Panda with the finger joints locked: 7 revolute joints."""
    urdf = example_robot_data_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    full = pin.buildModelFromUrdf(str(urdf))
    lock = [full.getJointId(n) for n in full.names if "finger" in n]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    assert model.nq == 7, model.nq
    return model, model.createData(), model.getFrameId("panda_hand_tcp")


def get_state(task, model, how: str):
    t0 = time.perf_counter()
    if how == "solve":
        from wrenchplan.solve.algorithm import solve_task

        plan = solve_task(task, model)
        st = plan.optimized.state
        info = {"source": "solve_task (optimised plan)", "verdict": plan.verdict.status,
                "min_slack": plan.verdict.min_slack}
    else:
        from wrenchplan.solve.seeding import initial_guess
        from wrenchplan.solve.unoptimized import unoptimized_state

        st = unoptimized_state(model, task, initial_guess(model, task).q)
        info = {"source": "unoptimised reference state (IK + equilibrium, default K_a)"}
    info["seconds"] = time.perf_counter() - t0
    return st, info


def right_arm_q(model, state) -> np.ndarray:
    m = model.model
    return np.array([state.q[m.joints[m.getJointId(f"right_panda_joint{i}")].idx_q] for i in range(1, 8)])


def pieces(model, task, state):
    """The stages of ``check_state``, as separate closures on precomputed inputs."""
    q, f_e0, c, f_c0 = state.q, task.wrench_set.nominal, task.contact, state.f_c
    K_geo = model.geometric_stiffness(q, f_c0, f_e0)
    J_e = model.jacobian(q, model.task_frame, task.task_rows)
    J_c = model.jacobian(q, model.support_frame, c.rows)
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(state.K_a), K_geo.total)
    maps = compute_stiffness_maps(Kbar, J_e, model.act_idx, state.K_a, model.tau_lim, J_c)
    V = task.wrench_set.vertices
    lo, hi = clip_box(V, f_e0)
    Ab, bb = box_halfspaces(lo, hi)
    At, bt = torque_halfspaces(state.tau_a, maps.B_tau, f_e0, model.tau_min, model.tau_max)
    Ac, bc = mapped_contact_halfspaces(f_c0, maps.B_c, f_e0, c)
    H = [(np.vstack([At, Ab]), np.concatenate([bt, bb])), (np.vstack([Ac, Ab]), np.concatenate([bc, bb])),
         (np.vstack([At, Ac, Ab]), np.concatenate([bt, bc, bb]))]

    def H_normalised():
        out = []
        for A, b in H:
            s = np.linalg.norm(A, axis=1)
            out.append((A / s[:, None], b / s))
        return out

    Hn = H_normalised()

    def kgeo():
        model.geometric_stiffness(q, f_c0, f_e0)

    def jacobians_kbar():
        model.jacobian(q, model.task_frame, task.task_rows)
        model.jacobian(q, model.support_frame, c.rows)
        effective_stiffness(model.K_f_full(), model.embed_actuated(state.K_a), K_geo.total)

    def stiffness_maps():
        compute_stiffness_maps(Kbar, J_e, model.act_idx, state.K_a, model.tau_lim, J_c)

    response = VertexResponse.from_maps(maps, f_e0, state.tau_a, f_c0)
    box = TorqueBox.of(model)

    def polytopes():
        wrench_polytopes(V, response, box, c)

    interiors = [chebyshev_center(A, b)[0] for A, b in Hn]

    def qhull_only():
        """The three qhull halfspace intersections alone, interior points given."""
        for (A, b), x in zip(Hn, interiors):
            HalfspaceIntersection(np.hstack([A, -b[:, None]]), x)

    def inclusion_check():
        check_response(V, response, box, task.margins, c)

    def analysis():
        analyze_state(model, task, state)

    return {
        "K_geo": kgeo, "jacobians_and_Kbar": jacobians_kbar, "stiffness_maps": stiffness_maps,
        "inclusion_check": inclusion_check, "polytopes": polytopes,
        "polytopes.qhull_only": qhull_only, "analyze_state": analysis,
    }


def time_interleaved(fns: dict, repeats: int, warmup: int = 5) -> dict:
    """Median (and quartiles) of ``repeats`` timings of every function, interleaved."""
    for f in fns.values():
        for _ in range(warmup):
            f()
    samples = {k: [] for k in fns}
    for _ in range(repeats):
        for k, f in fns.items():
            t0 = time.perf_counter()
            f()
            samples[k].append(time.perf_counter() - t0)
    out = {}
    for k, s in samples.items():
        qs = statistics.quantiles(s, n=4)
        out[k] = {"median_s": statistics.median(s), "q1_s": qs[0], "q3_s": qs[2], "min_s": min(s), "n": len(s)}
    return out, samples


def bench_task(name: str, how: str, repeats: int, panda) -> dict:
    task, model = load_task_and_model(ROOT / "tasks" / f"{name}.yaml")
    state, info = get_state(task, model, how)
    print(f"{name}: state from {info['source']} in {info['seconds']:.1f} s", file=sys.stderr, flush=True)
    pm, pd, tcp = panda
    qr = right_arm_q(model, state)
    J = np.array(pin.computeFrameJacobian(pm, pd, qr, tcp, pin.LOCAL_WORLD_ALIGNED)[:3])
    g = np.array(pin.computeGeneralizedGravity(pm, pd, qr))
    t_max = np.array(pm.effortLimit)
    t_min = -t_max

    def wrenchplan_full():
        """The W_e computation (the analysis and the polytopes; without the mesh clearance
        check, which check_state adds since issue 12 and which is timed separately)."""
        a = analyze_state(model, task, state)
        polytopes_of(model, task, state, a)

    def wrenchplan_check_state():
        check_state(model, task, state)

    def pycapacity_call():
        force_polytope(J, t_max, t_min, g)

    def pycapacity_with_model():
        Jq = np.array(pin.computeFrameJacobian(pm, pd, qr, tcp, pin.LOCAL_WORLD_ALIGNED)[:3])
        gq = np.array(pin.computeGeneralizedGravity(pm, pd, qr))
        force_polytope(Jq, t_max, t_min, gq)

    fns = {"wrenchplan.W_e": wrenchplan_full, "wrenchplan.check_state+clearance": wrenchplan_check_state,
           "pycapacity.force_polytope": pycapacity_call,
           "pycapacity.force_polytope+J+g": pycapacity_with_model}
    fns.update({f"wrenchplan.{k}": f for k, f in pieces(model, task, state).items()})
    stats, samples = time_interleaved(fns, repeats)
    wp = np.array(samples["wrenchplan.W_e"])
    pc = np.array(samples["pycapacity.force_polytope"])
    calls = [0]
    orig = wp_polytope.chebyshev_center

    def counting(A, b):
        calls[0] += 1
        return orig(A, b)

    wp_polytope.chebyshev_center = counting
    try:
        chk = check_state(model, task, state)
    finally:
        wp_polytope.chebyshev_center = orig
    P = force_polytope(J, t_max, t_min, g)
    return {
        "task": name, "state": info,
        "sizes": {
            "wrenchplan": {"n": int(model.nv), "n_a": int(model.n_a), "n_c": int(task.contact.rows),
                           "n_e": int(task.task_rows), "contact": task.contact.type,
                           "desired_vertices": int(len(task.wrench_set.vertices)),
                           "halfspaces_W_e": int(len(chk.polytopes.feasible.b)),
                           "vertices_W_e": int(len(chk.polytopes.feasible.vertices)),
                           "vertices_W_e_tau": int(len(chk.polytopes.torque.vertices)),
                           "vertices_W_e_c": int(len(chk.polytopes.contact.vertices))},
            "pycapacity": {"n": 7, "rows": 3, "vertices": int(np.asarray(P.vertices).shape[1])},
        },
        "panda_q": qr,
        "timings": stats,
        "ratio_wrenchplan_over_pycapacity": stats["wrenchplan.W_e"]["median_s"] / stats["pycapacity.force_polytope"]["median_s"],
        "ratio_median_of_pairs": float(np.median(wp / pc)),
        "ratio_vs_pycapacity_with_J_and_g": stats["wrenchplan.W_e"]["median_s"] / stats["pycapacity.force_polytope+J+g"]["median_s"],
        "feasible": chk.verdict.accepted,
        "chebyshev_LP_calls_per_check_state": calls[0],
    }


def summary_markdown(res: dict) -> str:
    ms = lambda s: f"{1e3 * s:.2f}"
    lines = ["### W_e computation: wrenchplan (dual Panda, n = 18, with support contact) vs pycapacity (one Panda, n = 7)", "",
             f"Median of {res['repeats']} interleaved runs after warm-up, time.perf_counter, {res['cpus']} CPUs, "
             f"load average {res['loadavg_start'][0]:.2f} at start. Goal: ratio <= 1.0.", "",
             "| task | wrenchplan W_e (analysis + polytopes) [ms] | pycapacity force_polytope [ms] | ratio | ratio (median of pairs) "
             "| pycapacity incl. J, g [ms] | check_state incl. the mesh clearance check (issue 12) [ms] |",
             "|---|---|---|---|---|---|---|"]
    for t in res["tasks"]:
        s = t["timings"]
        lines.append(f"| {t['task']} | {ms(s['wrenchplan.W_e']['median_s'])} | {ms(s['pycapacity.force_polytope']['median_s'])} "
                     f"| {t['ratio_wrenchplan_over_pycapacity']:.2f} | {t['ratio_median_of_pairs']:.2f} | {ms(s['pycapacity.force_polytope+J+g']['median_s'])} "
                     f"| {ms(s['wrenchplan.check_state+clearance']['median_s'])} |")
    lines += ["", "Where wrenchplan's time goes (median [ms]; `polytopes` = wrench_polytopes: the W_e^d hull and the "
              "halfspace intersections W_e^tau, W_e^c, W_e with vertices, of which `qhull` = the three qhull calls alone; `LPs` = Chebyshev-centre "
              "LPs per check_state (fallback when f_e* is not inside); `analyze_state` = everything but the polytopes):", "",
              "| task | K_geo | J + Kbar | maps | inclusion check | polytopes | of which qhull | LPs | analyze_state | W_e total |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for t in res["tasks"]:
        s = t["timings"]
        g = lambda k: ms(s[f"wrenchplan.{k}"]["median_s"])
        lines.append(f"| {t['task']} | {g('K_geo')} | {g('jacobians_and_Kbar')} | {g('stiffness_maps')} | {g('inclusion_check')} "
                     f"| {g('polytopes')} | {g('polytopes.qhull_only')} | {t['chebyshev_LP_calls_per_check_state']} | {g('analyze_state')} | {ms(s['wrenchplan.W_e']['median_s'])} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="W_e computation: wrenchplan vs pycapacity")
    ap.add_argument("--tasks", default="bilateral_I,friction_II", help="reference task names (tasks/NAME.yaml)")
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--state", choices=("solve", "reference"), default="solve",
                    help="solve: the optimised plan (solve_task at start); reference: the cheap unoptimised state")
    ap.add_argument("--out", default=str(RESULTS / "polytopes.json"))
    args = ap.parse_args(argv)
    panda = panda_fixed_base()
    res = {"provenance": provenance(), "benchmark": "polytopes", "python": platform.python_version(), "numpy": np.__version__,
           "pinocchio": pin.__version__, "cpus": os.cpu_count(), "repeats": args.repeats,
           "loadavg_start": os.getloadavg(), "tasks": []}
    for name in [s.strip() for s in args.tasks.split(",") if s.strip()]:
        res["tasks"].append(bench_task(name, args.state, args.repeats, panda))
    res["loadavg_end"] = os.getloadavg()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1, default=lambda o: o.tolist() if isinstance(o, np.ndarray) else float(o)))
    return publish(out, summary_markdown(res))


if __name__ == "__main__":
    sys.exit(main())
