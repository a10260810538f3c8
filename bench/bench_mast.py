"""Chapter 2 / Sec. 3.6.1 numbers on the mast telerobot (robots/mast_iiwa.yaml), in one run.

* the mast's bending modes at q = 0 (eig M_f^-1 K_f);
* energy conservation of the undamped, uncontrolled model (symplectic Euler, two steps);
* passive decomposition residuals (eqs. 2.9, 2.13) at a random state;
* simulation speed at 1 kHz (implicit mast springs), proposed (2.17)+(2.20) vs the baselines
  and the uncontrolled model, median of ``--repeat`` runs of ``--speed-seconds`` s (goal: >= 5x);
* every shipped scenario (scenarios/*.yaml): x_s and EE error RMS per controller and the ratio of
  each baseline to the proposed controller, beside the thesis's hardware numbers;
* Sec. 3.6.1(a): W_e^tau (3.21) by the no-feedback stiffness map (3.14), with and without the
  support, at the solved plan of tasks/mast/friction_wall.yaml: extents along x, y, z;
* Sec. 3.6.1(c): ``solve`` on tasks/mast/*.yaml (feasible?, binding constraint, time).

    python bench/bench_mast.py [--repeat 3] [--speed-seconds 3] [--skip-solve]

Writes bench/results/mast.json and mast.md.
"""

from __future__ import annotations

import argparse
import glob
import importlib.util
import json
import os
import statistics
import sys
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")   # one thread: a shared 2-core machine, 28x28 matrices

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _common import RESULTS, provenance, publish  # noqa: E402
from wrenchplan.io.robot_file import read_robot_spec  # noqa: E402
from wrenchplan.io.scenario_file import read_scenario  # noqa: E402
from wrenchplan.mast.controllers import ArmReference, default_gains, make_controller  # noqa: E402
from wrenchplan.mast.decomposition import coriolis_matrix, decompose  # noqa: E402
from wrenchplan.mast.robot import MastRobot, default_robot_path  # noqa: E402
from wrenchplan.mast.scenarios import PushSpec, run_scenario  # noqa: E402
from wrenchplan.mast.simulation import simulate  # noqa: E402
from wrenchplan.mast.support_analysis import extent, no_feedback_torque_map  # noqa: E402

THESIS = {  # hardware, thesis Sec. 2.5.2: x_s RMS [mm] with / without vibration control
    "push_x": (1.824, 12.231), "push_y": (1.923, 8.859),
    "command_x": (1.012, 11.828), "command_y": (0.799, 7.397),
}


def modes():
    spec = importlib.util.spec_from_file_location("b", ROOT / "robots" / "build_mast_iiwa.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    (f_k, f_kg), _, total = mod.modes()
    return {"hz": [round(float(f), 3) for f in f_k], "hz_with_gravity": [round(float(f), 3) for f in f_kg],
            "total_mass_kg": round(total, 2)}


def energy(robot, q0):
    out = {}
    for dt in (2e-4, 1e-4):
        res = simulate(robot, q0, np.zeros(robot.nv), None, 0.25, dt=dt, integrator="symplectic", damping=False,
                       record_every=int(round(2e-3 / dt)))
        E = np.array([robot.energy(q, v) for q, v in zip(res.q, res.v)])
        kin = max(0.5 * v @ robot.mass_matrix(q) @ v for q, v in zip(res.q, res.v))
        out[f"dt={dt:g}"] = {"max_energy_error_J": float(np.abs(E - E[0]).max()), "peak_kinetic_J": float(kin)}
    return out


def decomposition(robot, q0):
    rng = np.random.default_rng(3)
    q = q0.copy()
    q[robot.mast] += rng.normal(scale=2e-3, size=12)
    q[robot.arms] += rng.normal(scale=0.3, size=14)
    v = rng.normal(scale=0.5, size=robot.nv)
    eps, m, n = 1e-6, robot.model, robot.nv
    S_ = lambda x: decompose(robot, x).S
    qp, qm = pin.integrate(m, q, eps * v), pin.integrate(m, q, -eps * v)
    S, Sdot = S_(q), (S_(qp) - S_(qm)) / (2 * eps)
    Mb = lambda x: S_(x).T @ robot.mass_matrix(x) @ S_(x)
    Mbd = (Mb(qp) - Mb(qm)) / (2 * eps)
    M = robot.mass_matrix(q)
    Cb = S.T @ (M @ Sdot + coriolis_matrix(robot, q, v) @ S)
    L, E = slice(0, n - 2), slice(n - 2, n)
    skew = lambda X: float(np.abs(X + X.T).max())
    t = time.perf_counter()
    for _ in range(200):
        decompose(robot, q)
    return {"offdiag_SMS_max": float(np.abs((S.T @ M @ S)[L, E]).max()),
            "skew_residual_L": skew(Mbd[L, L] - 2 * Cb[L, L]), "skew_residual_E": skew(Mbd[E, E] - 2 * Cb[E, E]),
            "C_LE_plus_C_EL_T": float(np.abs(Cb[L, E] + Cb[E, L].T).max()), "Cbar_max": float(np.abs(Cb).max()),
            "decompose_ms": (time.perf_counter() - t) / 200 * 1e3}


def speed(robot, q0, seconds, repeat):
    gains = default_gains(robot, q0)
    ref = ArmReference.hold(q0[robot.arms])
    push = PushSpec(force=(0.0, 300.0, 0.0), start=0.2, duration=0.3)
    dist = lambda t: [(robot.stage_end, push.value(t))]
    out = {}
    for name in ("uncontrolled", "impedance", "no_vibration_control", "proposed"):
        walls, cpus = [], []
        for _ in range(repeat):
            ctrl = None if name == "uncontrolled" else make_controller(name, robot, ref, gains, q0)
            res = simulate(robot, q0, np.zeros(robot.nv), ctrl, seconds, 1e-3, dist, record_every=10)
            walls.append(res.wall_time), cpus.append(res.cpu_time)
        w, c = statistics.median(walls), statistics.median(cpus)
        out[name] = {"wall_s": w, "cpu_s": c, "real_time_factor": seconds / w, "real_time_factor_cpu": seconds / c,
                     "us_per_step": w / (seconds * 1e3) * 1e6}
    return out


def scenarios(robot):
    out = {}
    for path in sorted(glob.glob(str(ROOT / "scenarios" / "*.yaml"))):
        spec = read_scenario(Path(path))
        runs = run_scenario(robot, spec)
        m = {n: {k: (round(v, 4) if isinstance(v, (int, float)) else v) for k, v in r.metrics.items()}
             for n, r in runs.items()}
        p = runs["proposed"].metrics
        ratio = {n: {"x_s": r.metrics["x_s_error_rms_mm"] / max(p["x_s_error_rms_mm"], 1e-12),
                     "ee": r.metrics["ee_error_rms_mm"] / max(p["ee_error_rms_mm"], 1e-12)}
                 for n, r in runs.items() if n != "proposed"}
        out[spec.name] = {"metrics": m, "ratio_to_proposed": ratio, "thesis_x_s_rms_mm": THESIS.get(spec.name)}
    return out


def support(skip_solve):
    from wrenchplan.api import solve_file

    out = {}
    for path in sorted(glob.glob(str(ROOT / "tasks" / "mast" / "*.yaml"))):
        name = Path(path).stem
        if skip_solve:
            continue
        t = time.perf_counter()
        plan = solve_file(Path(path))
        wall = time.perf_counter() - t
        v = plan.verdict
        entry = {"feasible": bool(plan.feasible), "solve_s": wall, "verdict": str(getattr(v, "summary", v))[:300]}
        st, rm = plan.optimized.state, plan.model
        f_e, f_c = np.asarray(plan.task.wrench_set.nominal, float), np.asarray(st.f_c, float)
        K_a = np.asarray(st.K_a, float)
        ext = {}
        for with_support in (False, True):
            tm = no_feedback_torque_map(rm, np.asarray(st.q), f_c, f_e, K_a, with_support)
            key = "support" if with_support else "no_support"
            ext[key] = {}
            for axis, d in zip("xyz", np.eye(3)):
                e = extent(rm, tm, np.asarray(st.tau_a), f_e, d)
                ext[key][axis] = {"chord_N": [e.t_minus, e.t_plus], "binding": [e.binding_minus, e.binding_plus],
                                  "extent_N": [e.lo, e.hi]}
        entry["W_e_tau_no_feedback"] = ext
        section_figure(rm, st, f_e, f_c, K_a, name)
        if name == "friction_wall":
            entry["force_ramp"] = ramp(st, rm, f_e, ext)
        entry["y_extent_ratio_support_over_none"] = (np.diff(ext["support"]["y"]["extent_N"])[0]
                                                     / np.diff(ext["no_support"]["y"]["extent_N"])[0])
        entry["y_chord_ratio_support_over_none"] = (np.diff(ext["support"]["y"]["chord_N"])[0]
                                                    / np.diff(ext["no_support"]["y"]["chord_N"])[0])
        out[name] = entry
    return out


def section_figure(rm, st, f_e, f_c, K_a, name):
    """Fig. 3.8 analogue: the f_z = f_z* section of W_e^tau (no feedback), with and without support."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.spatial import HalfspaceIntersection

    from wrenchplan.statics.wrench_space import torque_halfspaces

    fig, ax = plt.subplots(figsize=(5, 4.5))
    for with_support, style in ((False, "r-"), (True, "b--")):
        tm = no_feedback_torque_map(rm, np.asarray(st.q), f_c, f_e, K_a, with_support)
        A, b = torque_halfspaces(np.asarray(st.tau_a), tm.B_tau, f_e, rm.tau_min, rm.tau_max)
        A2, b2 = A[:, :2], b - A[:, 2] * f_e[2]
        hs = HalfspaceIntersection(np.hstack([A2, -b2[:, None]]), f_e[:2])
        P = hs.intersections
        c = P.mean(axis=0)
        P = P[np.argsort(np.arctan2(P[:, 1] - c[1], P[:, 0] - c[0]))]
        P = np.vstack([P, P[:1]])
        ax.plot(P[:, 0], P[:, 1], style, label="with support" if with_support else "without support")
    ax.plot(f_e[0], f_e[1], "k+", label="f_e*")
    ax.set_xlabel("f_x [N]"), ax.set_ylabel("f_y [N]"), ax.legend(), ax.axis("equal")
    ax.set_title(f"W_e^tau (no feedback), f_z = {f_e[2]:.0f} N: {name}")
    fig.tight_layout()
    fig.savefig(RESULTS / f"mast_we_tau_{name}.png", dpi=100)


def ramp(st, rm, f_e, ext):
    """Sec. 3.6.1(b): force ramp 0 -> 200 N along +x at the right tool (Figs. 3.6-3.7) + figures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wrenchplan.mast.support_simulation import run_force_ramp

    robot = MastRobot(read_robot_spec(default_robot_path()))
    runs = run_force_ramp(robot, rm, st.q, st.tau_a, st.f_c, st.K_a, f_e, [200.0, 0.0, 0.0], duration=5.0)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for name, r in runs.items():
        axes[0].plot(r.t, 1e3 * np.linalg.norm(r.ee_error, axis=1), label=name)
        axes[1].plot(r.t, np.abs(r.tau_use).max(axis=1), label=f"{name}: max over joints")
        axes[1].plot(r.t, np.abs(r.tau_use[:, :2]).max(axis=1), ls=":", label=f"{name}: stage")
    axes[0].set_xlabel("time [s] (force 0 -> 200 N)"), axes[0].set_ylabel("|EE error| [mm]"), axes[0].legend()
    axes[1].axhline(1.0, color="k", lw=0.8), axes[1].set_xlabel("time [s]"), axes[1].set_ylabel("|tau| / tau_max")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "mast_force_ramp.png", dpi=100)
    out = {n: r.summary() for n, r in runs.items()}
    fc = runs["chapter3"].f_c[-1]
    out["chapter3"]["final_f_c_N"] = fc.tolist()
    out["chapter3"]["final_friction_ratio"] = float(np.linalg.norm(fc[1:]) / max(abs(fc[0]), 1e-9))
    return out


def markdown(res):
    lines = ["## Mast telerobot (thesis Ch. 2, Sec. 3.6.1) — `bench/bench_mast.py`", "",
             f"load average {res['loadavg_start']} -> {res['loadavg_end']}; total {res['total_s']:.0f} s", "",
             f"Mast modes at q = 0 [Hz]: {', '.join(str(f) for f in res['modes']['hz'][:6])}, ... "
             f"(total mass {res['modes']['total_mass_kg']} kg)", ""]
    e = res["energy"]
    lines += ["Energy, undamped and uncontrolled, 0.25 s, symplectic Euler: " + "; ".join(
        f"{k}: max error {v['max_energy_error_J']:.3g} J of {v['peak_kinetic_J']:.0f} J peak kinetic" for k, v in e.items()), ""]
    d = res["decomposition"]
    lines += [f"Decomposition: max |offdiag S^T M S| {d['offdiag_SMS_max']:.1e}; skew residual L {d['skew_residual_L']:.1e}, "
              f"E {d['skew_residual_E']:.1e} (|Cbar| max {d['Cbar_max']:.0f}); decompose {d['decompose_ms']:.3f} ms", ""]
    lines += ["| controller (3 s push, 1 kHz) | wall [s] | real-time factor (wall) | CPU [s] | real-time factor (CPU) | us/step (wall) |",
              "|---|---|---|---|---|---|"]
    for n, s in res["speed"].items():
        lines.append(f"| {n} | {s['wall_s']:.2f} | {s['real_time_factor']:.1f}x | {s['cpu_s']:.2f} | "
                     f"{s['real_time_factor_cpu']:.1f}x | {s['us_per_step']:.0f} |")
    lines += ["", "| scenario | controller | x_s RMS [mm] | EE RMS [mm] | stage use | arm use | x_s ratio to proposed | thesis x_s RMS with/without [mm] |",
              "|---|---|---|---|---|---|---|---|"]
    for sc, r in res["scenarios"].items():
        for n, m in r["metrics"].items():
            ratio = r["ratio_to_proposed"].get(n, {}).get("x_s")
            th = r["thesis_x_s_rms_mm"]
            lines.append(f"| {sc} | {n} | {m['x_s_error_rms_mm']:.3f} | {m['ee_error_rms_mm']:.2f} | "
                         f"{m['peak_torque_use_stage']:.2f} | {m['peak_torque_use_arms']:.2f} | "
                         f"{'' if ratio is None else f'{ratio:.0f}x'} | {'' if th is None else f'{th[0]} / {th[1]}'} |")
    for name, s in res["support"].items():
        lines += ["", f"`solve tasks/mast/{name}.yaml`: feasible {s['feasible']}, {s['solve_s']:.0f} s. "
                  f"W_e^tau without feedback (3.14), chord through f_e* [N] and binding joint:", "",
                  "| axis | no support | with support |", "|---|---|---|"]
        for ax in "xyz":
            a, b = s["W_e_tau_no_feedback"]["no_support"][ax], s["W_e_tau_no_feedback"]["support"][ax]
            lines.append(f"| {ax} | {a['chord_N'][0]:.0f} .. {a['chord_N'][1]:.0f} ({a['binding'][1]}) | "
                         f"{b['chord_N'][0]:.0f} .. {b['chord_N'][1]:.0f} ({b['binding'][1]}) |")
        lines.append(f"\ny-extent ratio support / none: {s['y_extent_ratio_support_over_none']:.2f} "
                     f"(chord {s['y_chord_ratio_support_over_none']:.2f}); thesis Fig. 3.8: about 10")
        if "force_ramp" in s:
            lines += ["", "Force ramp 0 -> 200 N (+x) at the right tool, 5 s (Figs. 3.6-3.7, `mast_force_ramp.png`):", "",
                      "| controller | final EE error [mm] | peak torque use | peak stage use | first violation at |",
                      "|---|---|---|---|---|"]
            for n in ("chapter2", "chapter3"):
                m = s["force_ramp"][n]
                v = m["first_violation_force_N"]
                lines.append(f"| {n} | {m['final_ee_error_mm']:.1f} | {m['peak_torque_use']:.2f} | "
                             f"{m['peak_stage_use']:.3f} | {'none' if v is None else f'{v:.0f} N'} |")
            lines.append(f"\nchapter3 final support force {np.round(s['force_ramp']['chapter3']['final_f_c_N'], 1).tolist()} N, "
                         f"tangential/normal {s['force_ramp']['chapter3']['final_friction_ratio']:.3f} (mu = 0.3)")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--speed-seconds", type=float, default=3.0)
    ap.add_argument("--skip-solve", action="store_true", help="skip Sec. 3.6.1 (solves tasks/mast/*.yaml)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    robot = MastRobot(read_robot_spec(default_robot_path()))
    q0 = robot.static_equilibrium(robot.configuration())
    res = {"provenance": provenance(), "loadavg_start": os.getloadavg()}
    res["modes"] = modes()
    res["energy"] = energy(robot, q0)
    res["decomposition"] = decomposition(robot, q0)
    res["speed"] = speed(robot, q0, args.speed_seconds, args.repeat)
    res["scenarios"] = scenarios(robot)
    res["support"] = support(args.skip_solve)
    res["loadavg_end"] = os.getloadavg()
    res["total_s"] = time.perf_counter() - t0
    out = RESULTS / "mast.json"
    out.write_text(json.dumps(res, indent=2, default=float) + "\n")
    return publish(out, markdown(res))


if __name__ == "__main__":
    sys.exit(main())
