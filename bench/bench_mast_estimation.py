"""Mast modes and IMU estimation on robots/mast_iiwa.yaml (issue 10, items 1 and 4).

Measures, in one run:

* POD of a simulated task-emulating excitation (thesis eq. 2.3): singular values, energy of
  the first 2 and 4 modes (thesis 0.943 / 0.987), plain and ``M^1/2``-weighted, and for a
  second excitation without arm/stage motion (tool impacts only);
* optimal IMU placement (2.24) for 1..6 IMUs and the RMS error of the mast-end position
  estimate against the simulated ground truth (a second run, other seed), per estimator
  ((2.25), (2.25)+(2.26), Gaussian modal posterior), predicted (``sqrt tr C_e``) and measured
  (thesis hardware: 2.82 mm with 2 IMUs);
* the POD of the same snapshots seen through 6 noisy IMUs (what a hardware record holds);
* the 2-IMU error for three seeds and for tilt noise 0.005 / 0.01 / 0.02 / 0.05 deg;
* the cost of one observer call (tilts + rates -> q_f, qdot_f, psi) against one pinocchio ABA
  of the 28-DoF model, side by side.

    python bench/bench_mast_estimation.py          # ~3 min -> bench/results/mast_estimation.{json,md}
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _common import RESULTS, provenance, publish  # noqa: E402

from wrenchplan.io.results import dumps  # noqa: E402
from wrenchplan.io.robot_file import read_robot_spec  # noqa: E402
from wrenchplan.mast.excitation import simulate_excitation  # noqa: E402
from wrenchplan.mast.imu import measure_mast  # noqa: E402
from wrenchplan.mast.modes import compute_pod  # noqa: E402
from wrenchplan.mast.modes_study import ModesStudySpec, run_modes_study, task_excitation  # noqa: E402
from wrenchplan.mast.robot import MastRobot  # noqa: E402

THESIS = {"energy_2": 0.943, "energy_4": 0.987, "rms_2_imus_mm": 2.82}


def closed_loop_on_estimate(robot, st, duration=3.0, extra=()):
    """Push on the platform (x at 0.2 s, y at 1.5 s, 200 N half-sines): the proposed controller
    (10a's wrenchplan.mast.controllers) on the true state vs on IMU estimates vs no vibration control."""
    from wrenchplan.mast import scenarios as sc
    from wrenchplan.mast.controllers import default_gains, make_controller
    from wrenchplan.mast.imu import ImuReader, ObservedController
    from wrenchplan.mast.estimation import place_imus
    from wrenchplan.mast.modes_study import make_observer
    from wrenchplan.mast.simulation import simulate

    spec = sc.ScenarioSpec(name="push", robot="", duration=duration, pushes=(
        sc.PushSpec(force=(200.0, 0.0, 0.0), start=0.2, duration=0.2),
        sc.PushSpec(force=(0.0, 200.0, 0.0), start=1.5, duration=0.2)))
    q0 = sc.initial_state(robot, spec)
    ref, _ = sc.build_reference(robot, q0, spec.trajectory, spec.duration, spec.dt)
    gains = default_gains(robot, q0, spec.stage_hz, spec.shape_hz)
    frames = [(robot.rm.frame_id(p.frame, "frame"), p) for p in spec.pushes]

    def dist(t):
        return [(fid, p.value(t)) for fid, p in frames]

    n_seg, n_f = len(st.sensing.segments), len(robot.mast)
    quiet = replace(st.sensing, tilt_std=0.0, rate_std=0.0)
    two = f"{len(st.observer.segments)} IMUs ({'+'.join(str(k + 1) for k in st.observer.segments)}), r={st.spec.r}"
    four = place_imus(st.sensing.H_list, st.sensing.tilt_noise(), 4, st.pod.modes, st.pod.covariance(),
                      st.sensing.S, n_f, "modal-map").segments
    cases = [("proposed, true mast state", "proposed", None, None, None),
             (f"proposed, {two}, {st.spec.method}", "proposed", st.observer, None, None),
             (f"proposed, {two}, {st.spec.method}, noise-free IMUs", "proposed", st.observer, quiet, None),
             *[(f"proposed, {two}, {st.spec.method}, IMU low-pass {fc:.0f} Hz", "proposed", st.observer, None, fc)
               for fc in (20.0, 40.0, 80.0)],
             *[(label, "proposed", obs, None, None) for label, obs in extra],
             (f"proposed, 4 IMUs ({'+'.join(str(k + 1) for k in four)}), r={n_f}, modal-map", "proposed",
              make_observer(st, four, n_f, "modal-map"), None, None),
             (f"proposed, {n_seg} IMUs, r={n_f}, modal-map", "proposed",
              make_observer(st, tuple(range(n_seg)), n_f, "modal-map"), None, None),
             ("no vibration control", "no_vibration_control", None, None, None)]
    out = []
    for label, name, observer, sensing, cutoff in cases:
        ctrl = make_controller(name, robot, ref, gains, q0, True)
        if observer is not None:
            reader = ImuReader(robot.model, sensing or st.sensing, observer.segments, cutoff, spec.dt)
            ctrl = ObservedController(ctrl, robot.model, reader, observer, seed=0)
        sim = simulate(robot, q0, np.zeros(robot.nv), ctrl, spec.duration, spec.dt, dist, record_every=10)
        e = sim.x_s - robot.x_s(q0)
        out.append({"case": label, "x_s_rms_mm": 1e3 * float(np.sqrt(np.mean(np.sum(e**2, axis=1)))),
                    "x_s_max_mm": 1e3 * float(np.abs(e).max()), "wall_s": sim.wall_time})
    return out


def _time_us(fn, repeats=2000):
    fn()
    samples = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        samples.append((time.perf_counter() - t0) / repeats * 1e6)
    return statistics.median(samples)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="training excitation [s]")
    ap.add_argument("--validation", type=float, default=30.0, help="ground-truth run [s]")
    ap.add_argument("--out", type=Path, default=RESULTS / "mast_estimation.json")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    robot = MastRobot(read_robot_spec(ROOT / "robots" / "mast_iiwa.yaml"))
    base = ModesStudySpec(duration=args.duration, validation_duration=args.validation)
    t0 = time.perf_counter()
    st = run_modes_study(robot, base)
    t_study = time.perf_counter() - t0
    st_open = run_modes_study(robot, replace(base, training="open-loop", max_imus=2))
    segs = st.sensing.segments
    rows = [{"n_imus": r.n_imus, "segments": [segs[k] for k in r.placement.segments],
             "predicted_rms_mm": {k: 1e3 * v for k, v in r.predicted_rms.items()},
             "measured_rms_mm": {k: 1e3 * v for k, v in r.measured_rms.items()},
             "measured_rms_xy_mm": {k: [1e3 * x for x in v] for k, v in r.measured_rms_xy.items()}}
            for r in st.rows]
    # impacts only: no arm/stage motion
    q0 = robot.static_equilibrium(robot.configuration())
    ex = replace(task_excitation(len(robot.act), tuple(int(k) for k in robot.act_stage), 0, args.duration),
                 amplitude=0.0)
    d = simulate_excitation(robot.model, robot.mast, robot.act, robot.rm.spec.K_f, robot.rm.spec.B_f, q0, ex)
    pod_imp = compute_pod(d.q[:, robot.mast])
    # the training snapshots as hardware would record them: through 6 IMUs (H invertible), noisy
    all6 = tuple(range(len(st.sensing.segments)))
    tilt6, _, _ = measure_mast(robot.model, st.sensing, st.train.q[:, robot.mast], st.train.v[:, robot.mast], all6,
                               np.random.default_rng(7))
    pod_imu = compute_pod(np.linalg.solve(st.sensing.stacked(all6), tilt6.T).T)
    # 2-IMU error across seeds and noise levels
    seeds = []
    for seed in (1, 2):
        s2 = run_modes_study(robot, replace(base, seed=seed, max_imus=2))
        seeds.append({"seed": seed, "segments": [segs[k] for k in s2.row(2).placement.segments],
                      "rms_mm": 1e3 * s2.row(2).measured_rms["map"], "energy_2": s2.pod.energy(2),
                      "energy_4": s2.pod.energy(4)})
    seeds.insert(0, {"seed": 0, "segments": rows[1]["segments"], "rms_mm": rows[1]["measured_rms_mm"]["map"],
                     "energy_2": st.pod.energy(2), "energy_4": st.pod.energy(4)})
    noise = []
    for deg in (0.005, 0.01, 0.02, 0.05):
        s3 = run_modes_study(robot, replace(base, tilt_std=float(np.radians(deg)), max_imus=2))
        noise.append({"tilt_noise_deg": deg, "segments": [segs[k] for k in s3.row(2).placement.segments],
                      "rms_mm": {k: 1e3 * v for k, v in s3.row(2).measured_rms.items()}})
    # observer call vs one ABA (side by side)
    obs = st.observer
    tilt = np.zeros(obs.position.H.shape[0])
    q, v, tau = robot.configuration(), np.zeros(robot.nv), np.zeros(robot.nv)
    t_obs = _time_us(lambda: obs.estimate(tilt, tilt))
    t_aba = _time_us(lambda: pin.aba(robot.model, robot.data, q, v, tau))
    try:
        closed = closed_loop_on_estimate(robot, st, extra=[(
            f"proposed, {len(st_open.observer.segments)} IMUs, r={base.r}, {base.method}, POD of open-loop data only",
            st_open.observer)])
    except Exception as exc:  # 10a's controller API may change under this script
        closed = [{"case": f"not run: {type(exc).__name__}: {exc}"}]
    r2 = st.row(2)
    result = {
        "robot": "mast_iiwa",
        "settings": {"duration_s": args.duration, "validation_s": args.validation, "modes_r": base.r,
                     "training": base.training, "closed_loop_s": base.closed_loop_duration,
                     "estimator": base.method, "tilt_noise_deg": float(np.degrees(base.tilt_std)),
                     "rate_noise_deg_s": float(np.degrees(base.rate_std)), "snapshots": st.pod.n_samples},
        "singular_values": st.pod.singular_values,
        "energy": {"first_2": st.pod.energy(2), "first_4": st.pod.energy(4)},
        "energy_mass_weighted": {"first_2": st.pod_weighted.energy(2), "first_4": st.pod_weighted.energy(4)},
        "energy_by_training_part": {k: {"first_2": p.energy(2), "first_4": p.energy(4),
                                        "singular_values": p.singular_values} for k, p in st.pod_parts.items()},
        "open_loop_training": {"segments_2_imus": [segs[k] for k in st_open.row(2).placement.segments],
                               "rms_2_imus_mm": 1e3 * st_open.row(2).measured_rms["map"]},
        "energy_impacts_only": {"first_2": pod_imp.energy(2), "first_4": pod_imp.energy(4),
                                "singular_values": pod_imp.singular_values},
        "energy_imu_snapshots": {"first_2": pod_imu.energy(2), "first_4": pod_imu.energy(4),
                                 "singular_values": pod_imu.singular_values},
        "thesis": THESIS,
        "placement_2_imus": rows[1]["segments"],
        "rms_2_imus_mm": rows[1]["measured_rms_mm"]["map"],
        "mast_end_motion_rms_mm": 1e3 * st.psi_rms_motion,
        "mast_end_velocity_rms_mm_s": 1e3 * st.velocity_motion_rms,
        "mast_end_velocity_error_rms_mm_s": 1e3 * st.velocity_rms,
        "imus": rows,
        "seeds": seeds,
        "noise_sweep": noise,
        "closed_loop_push": closed,
        "observer_call_us": t_obs, "aba_call_us": t_aba, "observer_over_aba": t_obs / t_aba,
        "study_seconds": t_study,
        "loadavg_start": load0, "loadavg_end": os.getloadavg(),
        **provenance(),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(dumps(result))
    po, pc = st.pod_parts["open-loop"], st.pod_parts["closed-loop"]
    md = [f"### Mast modes and estimation (`bench/bench_mast_estimation.py`: training {args.duration:.0f} s "
          f"open-loop excitation + {base.closed_loop_duration:.0f} s closed loop, validation {args.validation:.0f} s, "
          f"tilt noise {np.degrees(base.tilt_std):.3f} deg)", "",
          "| quantity | ours | thesis |", "|---|---|---|",
          f"| energy of first 2 modes | {st.pod.energy(2):.4f} (open-loop part {po.energy(2):.4f}, closed-loop part "
          f"{pc.energy(2):.4f}; M-weighted {st.pod_weighted.energy(2):.5f}; "
          f"impacts only {pod_imp.energy(2):.4f}; snapshots through 6 noisy IMUs {pod_imu.energy(2):.4f}) | 0.943 |",
          f"| energy of first 4 modes | {st.pod.energy(4):.5f} (impacts only {pod_imp.energy(4):.4f}; "
          f"through IMUs {pod_imu.energy(4):.4f}) | 0.987 |",
          f"| sigma_1..4 [rad^2] | {', '.join(f'{x:.3g}' for x in st.pod.singular_values[:4])} | "
          "6.91e-05, 6.98e-06, 2.64e-06, 9.35e-07 |",
          f"| 2-IMU placement | {', '.join(rows[1]['segments'])} | (not given) |",
          f"| mast-end RMS error, 2 IMUs | {r2.measured_rms['map'] * 1e3:.2f} mm (predicted "
          f"{r2.predicted_rms['map'] * 1e3:.2f}; motion RMS {st.psi_rms_motion * 1e3:.1f} mm) | 2.82 mm (hardware) |",
          "", "| IMUs | segments | pinv (2.25) | map (2.26) | modal-map r=4 | posterior, all modes |",
          "|---|---|---|---|---|---|"]
    for r in rows:
        m = r["measured_rms_mm"]
        md.append(f"| {r['n_imus']} | {', '.join(s.replace('mast_seg', '') for s in r['segments'])} | "
                  f"{m['pinv']:.2f} | {m['map']:.2f} | {m['modal-map']:.2f} | {m['modal-map-all-modes']:.2f} |")
    md += ["", f"POD of the open-loop excitation alone: 2 IMUs on "
           f"{'+'.join(segs[k].replace('mast_seg', '') for k in st_open.row(2).placement.segments)}, "
           f"{1e3 * st_open.row(2).measured_rms['map']:.2f} mm.",
           "2 IMUs, estimator map, RMS [mm] by tilt noise: " + ", ".join(
        f"{n['tilt_noise_deg']} deg: {n['rms_mm']['map']:.2f}" for n in noise),
        "2 IMUs by seed: " + ", ".join(f"seed {s['seed']}: {s['rms_mm']:.2f} mm on "
                                       f"{'+'.join(x.replace('mast_seg', '') for x in s['segments'])}" for s in seeds),
        f"observer call {t_obs:.1f} us vs pinocchio ABA {t_aba:.1f} us (ratio {t_obs / t_aba:.2f}); "
        f"mast-end velocity error {1e3 * st.velocity_rms:.1f} mm/s RMS of {1e3 * st.velocity_motion_rms:.0f} mm/s"]
    md += ["", "Push on the platform (200 N in x, then y), x_s error, controller on the true vs estimated mast state:",
           "", "| case | x_s RMS [mm] | x_s max [mm] |", "|---|---|---|"]
    for c in closed:
        md.append(f"| {c['case']} | {c.get('x_s_rms_mm', float('nan')):.2f} | {c.get('x_s_max_mm', float('nan')):.2f} |")
    return publish(args.out, "\n".join(md))


if __name__ == "__main__":
    raise SystemExit(main())
