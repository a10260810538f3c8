"""Simulation of the 28-DoF mast telerobot and the Chapter 2 controllers."""

import numpy as np
import pinocchio as pin
import pytest

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.mast.controllers import ArmReference, default_gains, make_controller
from wrenchplan.mast.decomposition import (coriolis_matrix, jacobian_time_variation, shape_coriolis,
                                           shape_projection)
from wrenchplan.mast.robot import MastRobot, default_robot_path
from wrenchplan.mast.simulation import simulate


@pytest.fixture(scope="module")
def robot():
    return MastRobot(read_robot_spec(default_robot_path()))


@pytest.fixture(scope="module")
def q0(robot):
    return robot.static_equilibrium(robot.configuration())


def test_undamped_uncontrolled_energy_conserved(robot, q0):
    """Symplectic Euler, no damping, tau_a = 0 (the arms fall under gravity): the energy error
    is first order in dt and below 2e-3 of the peak kinetic energy at dt = 1e-4 s."""
    drift, peak = [], []
    for dt in (2e-4, 1e-4):
        res = simulate(robot, q0, np.zeros(robot.nv), None, 0.25, dt=dt, integrator="symplectic",
                       damping=False, record_every=int(round(2e-3 / dt)))
        E = np.array([robot.energy(q, v) for q, v in zip(res.q, res.v)])
        kin = np.array([0.5 * v @ robot.mass_matrix(q) @ v for q, v in zip(res.q, res.v)])
        drift.append(np.abs(E - E[0]).max())
        peak.append(kin.max())
    assert peak[1] > 20.0                                 # a real motion, not a resting robot
    assert drift[1] < 2e-3 * peak[1]
    assert 1.6 < drift[0] / drift[1] < 2.4               # O(dt): an integration error, not a model error


def test_damped_mast_loses_energy(robot, q0):
    """Mast released from a bent shape, tau_a = 0, damping on: the implicit step loses energy."""
    q = q0.copy()
    q[robot.mast] += 2e-3
    res = simulate(robot, q, np.zeros(robot.nv), None, 0.3, dt=1e-3, record_every=50)
    E = [robot.energy(a, b) for a, b in zip(res.q, res.v)]
    assert E[-1] < E[0]


def test_stage_control_gives_closed_loop_2_18(robot, q0):
    """Under (2.17) the shape system obeys M_E xdd + C_E xd + B_E xd + K_E (x_s - x_d) = 0."""
    rng = np.random.default_rng(1)
    gains = default_gains(robot, q0)
    q = q0.copy()
    q[robot.mast] += rng.normal(scale=1e-3, size=12)
    q[robot.arms] += rng.normal(scale=0.1, size=14)
    v = rng.normal(scale=0.2, size=robot.nv)
    ctrl = make_controller("proposed", robot, ArmReference.hold(q0[robot.arms]), gains, q0, saturate=False)
    M = robot.mass_matrix(q)
    nle = pin.rnea(robot.model, robot.data, q, v, np.zeros(robot.nv))
    tau = np.zeros(robot.nv)
    tau[robot.act] = ctrl(0.0, q, v, M, nle)
    qdd = pin.aba(robot.model, robot.data, q, v, tau - robot.Kf @ q - robot.Bf @ v)
    J_h, Lambda, Dp = shape_projection(robot, q, M)
    Jdot = jacobian_time_variation(robot, q, v)
    xdd = J_h @ qdd + Jdot @ v
    C_E, _ = shape_coriolis(Lambda, Dp, coriolis_matrix(robot, q, v), Jdot, v)
    xd = J_h @ v
    resid = Lambda @ xdd + C_E @ xd + gains.B_E @ xd + gains.K_E @ (robot.x_s(q) - ctrl.x_s_d)
    scale = np.abs(gains.B_E @ xd).max()
    assert np.abs(resid).max() < 1e-8 * scale


def test_push_suppressed_by_stage_control(robot, q0):
    fid = robot.stage_end

    def push(t):
        f = 200.0 * np.sin(np.pi * (t - 0.1) / 0.2) if 0.1 <= t < 0.3 else 0.0
        return [(fid, np.array([0.0, f, 0.0]))]

    gains = default_gains(robot, q0)
    ref = ArmReference.hold(q0[robot.arms])
    rms = {}
    for name in ("proposed", "no_vibration_control"):
        res = simulate(robot, q0, np.zeros(robot.nv), make_controller(name, robot, ref, gains, q0), 1.2,
                       disturbance=push, record_every=5)
        rms[name] = np.sqrt(np.mean(np.sum((res.x_s - res.x_s[0]) ** 2, axis=1)))
    assert rms["proposed"] < 0.3 * rms["no_vibration_control"]


# ------------------------------------------------------------------ `wrenchplan simulate`
def _scenario(tmp_path, text):
    from wrenchplan.mast.robot import default_robot_path

    path = tmp_path / "sc.yaml"
    path.write_text(f"robot: {default_robot_path()}\n" + text)
    return path


def test_simulate_cli_writes_outputs(tmp_path):
    import json

    import xarray as xr
    from click.testing import CliRunner

    from wrenchplan.cli.simulate import simulate as cmd

    sc = _scenario(tmp_path, "name: short\nduration: 0.3\nrecord_every: 5\n"
                             "controllers: [proposed, no_vibration_control]\n"
                             "trajectory: {type: circle, radius: 0.05, period: 1.0, ramp: 0.2}\n"
                             "disturbance: [{force: [50, 0, 0], start: 0.05, duration: 0.1}]\n")
    out = tmp_path / "out"
    res = CliRunner().invoke(cmd, [str(sc), "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["controllers"]) == {"proposed", "no_vibration_control"}
    assert {"x_s_error.png", "ee_error.png", "ee_path.png", "torque_use.png", "timeseries.nc"} <= {p.name for p in out.iterdir()}
    ds = xr.open_dataset(out / "timeseries.nc")
    assert ds.sizes["controller"] == 2 and ds.sizes["time"] == 61 and ds.sizes["joint"] == 28
    np.testing.assert_allclose(ds["ee"] - ds["ee_desired"], ds["ee_error"], atol=1e-12)
    ds.close()
    again = CliRunner().invoke(cmd, [str(sc), "--out", str(out)])
    assert again.exit_code == 2 and "--overwrite" in again.output


@pytest.mark.parametrize("text, needle", [
    ("duration: 1.0\ncolour: red\n", "colour"),
    ("duration: 1.0\ncontrollers: [pid]\n", "no_vibration_control"),
    ("duration: -1\n", "duration"),
    ("duration: 1.0\ntrajectory: {type: spiral}\n", "trajectory.type"),
    ("duration: 1.0\ndisturbance: [{force: [1, 2], duration: 0.1}]\n", "disturbance[0].force"),
])
def test_simulate_cli_bad_input(tmp_path, text, needle):
    from click.testing import CliRunner

    from wrenchplan.cli.simulate import simulate as cmd

    res = CliRunner().invoke(cmd, [str(_scenario(tmp_path, text)), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert needle in res.output and len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------- Sec. 3.6.1 on the mast robot
@pytest.fixture(scope="module")
def supported_state(robot):
    """An equilibrium (E) with the tools pushing outwards (right +x, left -x) on two walls:
    mast rows solved by Newton, tau_a* from the actuated rows, K_a the default geometric mean."""
    rm = robot.rm
    q = robot.static_equilibrium(robot.configuration())
    f_e, f_c = np.array([60.0, 0.0, 0.0]), np.array([-60.0, 0.0, 0.0])
    ws = [(rm.support_frame, f_c), (rm.task_frame, f_e)]
    f = rm.flex_idx
    for _ in range(10):
        K = rm.geometric_stiffness(q, f_c, f_e).total + rm.K_f_full()
        q[f] -= np.linalg.solve(K[np.ix_(f, f)], rm.static_torque(q, ws)[f])
    assert np.linalg.norm(rm.static_torque(q, ws)[f]) < 1e-8
    lo, hi = rm.K_a_bounds
    return q, rm.static_torque(q, ws)[rm.act_idx], f_c, f_e, np.diag(np.sqrt(lo * hi))


def test_no_feedback_map_matches_dense_kkt(robot, supported_state):
    """B_tau of (3.20) with tau' = 0 against the KKT solve [Kbar J_c^T; J_c 0][dq; df_c] = [-J_e^T df; 0]."""
    from wrenchplan.mast.support_analysis import extent, no_feedback_torque_map

    rm = robot.rm
    q, tau, f_c, f_e, K_a = supported_state
    Kbar = rm.K_f_full() + rm.embed_actuated(K_a) + rm.geometric_stiffness(q, f_c, f_e).total
    J_e, J_c = rm.jacobian(q, rm.task_frame, 3), rm.jacobian(q, rm.support_frame, 3)
    df = np.array([3.0, -2.0, 1.0])
    kkt = np.block([[Kbar, J_c.T], [J_c, np.zeros((3, 3))]])
    dq = np.linalg.solve(kkt, np.concatenate([-J_e.T @ df, np.zeros(3)]))[: rm.nv]
    tm = no_feedback_torque_map(rm, q, f_c, f_e, K_a, with_support=True)
    np.testing.assert_allclose(tm.B_tau @ df, -K_a @ dq[rm.act_idx], rtol=1e-6, atol=1e-9)
    free = no_feedback_torque_map(rm, q, f_c, f_e, K_a, with_support=False)
    Kbar0 = rm.K_f_full() + rm.embed_actuated(K_a) + rm.geometric_stiffness(q, None, f_e).total
    np.testing.assert_allclose(free.B_tau @ df, K_a @ np.linalg.solve(Kbar0, J_e.T @ df)[rm.act_idx], rtol=1e-6)
    # the chord ends on the boundary of W_e^tau, inside the LP extent
    e = extent(rm, tm, tau, f_e, [0, 1, 0])
    for t_end in (e.t_minus, e.t_plus):
        tau_end = tau + tm.B_tau @ (t_end * np.array([0, 1.0, 0]))
        viol = np.maximum(tau_end - rm.tau_max, rm.tau_min - tau_end)
        assert abs(viol.max()) < 1e-6
    assert e.lo <= f_e[1] + e.t_minus + 1e-6 and e.hi >= f_e[1] + e.t_plus - 1e-6


def test_force_ramp_supported_holds_tool(robot, supported_state):
    from wrenchplan.mast.support_simulation import run_force_ramp

    q, tau, f_c, f_e, K_a = supported_state
    runs = run_force_ramp(robot, robot.rm, q, tau, f_c, K_a, f_e, [40.0, 0.0, 0.0], duration=0.6, record_every=20)
    s2, s3 = runs["chapter2"].summary(), runs["chapter3"].summary()
    assert s3["final_ee_error_mm"] < 0.5 * s2["final_ee_error_mm"]
    # the support takes the push: f_c grows (more negative x) by about the added task force
    fc = runs["chapter3"].f_c
    assert fc[-1][0] < fc[0][0] - 20.0


def test_fixed_base_reference_follows_the_circle(robot, q0):
    """The arm reference is the inverse kinematics of the path with the base frozen (Sec. 2.4)."""
    from wrenchplan.mast.scenarios import TrajectorySpec, build_reference

    traj = TrajectorySpec(kind="circle", radius=0.1, plane="yz", period=1.0, ramp=0.2)
    ref, desired = build_reference(robot, q0, traj, 0.6, 1e-3)
    q = q0.copy()
    for k in (0, 150, 300, 600):
        q[robot.arms] = ref.q[k]
        np.testing.assert_allclose(robot.frame_position(q, robot.task_frame), desired[k], atol=1e-8)
    radius = np.linalg.norm(desired[300:, 1:] - (desired[0, 1:] + [-0.1, 0.0]), axis=1)
    np.testing.assert_allclose(radius, 0.1, atol=1e-9)
    np.testing.assert_allclose(ref.qd[0], 0.0, atol=1e-4)          # starts at rest (smooth ramp)


def test_limit_use_counts_every_sample_beyond_a_limit():
    """Hand arrays: stage joints 0-1, arm joints 2-3; |tau|/tau_max peaks 31/30 on the stage and
    0.6 on the arms, |v|/v_max 1.5 (joint s2) on the stage and 1.9 (a1) on the arms; 3 samples
    beyond a velocity limit, 1 beyond a torque limit; a limit of 0 counts as none."""
    from wrenchplan.mast.scenarios import limit_use

    v = np.array([[0.1, 0.45, 1.0, 0.0], [-0.2, 0.3, -1.9, 5.0], [0.0, 0.0, 1.2, 0.0]])
    tau = np.array([[10.0, 0.0, 3.0, 1.0], [-31.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    use = limit_use(v, tau, [0.5, 0.3, 1.0, 0.0], [30.0, 0.0, 5.0, 5.0], ("s1", "s2", "a1", "a2"), [0, 1], [2, 3])
    assert use == {"peak_torque_use_stage": pytest.approx(31 / 30), "peak_torque_use_arms": pytest.approx(0.6),
                   "peak_velocity_use_stage": pytest.approx(1.5), "peak_velocity_use_arms": pytest.approx(1.9),
                   "peak_velocity_use_joint": "a1", "velocity_limit_violations": 3, "torque_limit_violations": 1}
