"""Closed-loop simulation of verify (verification/dynamics.py on the wrenchplan/sim core, sim/springs.py, controller.py,
trajectory.py): energy, rest, static hold vs (E), the PI loop (3.31), stick/slip."""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

from wrenchplan.api import load_task
from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.model import RobotModel
from wrenchplan.state import State
from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.sim.springs import ContactParams, CoulombSpring, PoseSpring
from wrenchplan.verification.controller import ControllerGains, build_controller, feedback_map
from wrenchplan.verification.dynamics import mechanical_energy, simulate
from wrenchplan.verification.nonlinear_static import Hold, solve_with_continuation
from wrenchplan.verification.plan import VerifyPlan
from wrenchplan.verification.run import SimulationOptions, build_contacts, simulate_plan
from wrenchplan.verification.trajectory import WrenchTrajectory, drilling_ramp, largest_push, vertex_tour

from conftest import PANDA_READY, ROBOTS, ROOT

F_C = np.array([-10.0, 0.0, 0.0])
F_E = np.array([10.0, 0.0, 0.0])
DT = 1e-3


def setup(model, make_state, K_a, q=None):
    """An exact equilibrium, its maps, pre-loaded support and wall springs, the controller."""
    st = make_state(model, np.zeros(model.nv) if q is None else q, F_C, F_E, K_a)
    Kg = model.geometric_stiffness(st.q, F_C, F_E).total
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(K_a), Kg)
    maps = compute_stiffness_maps(Kbar, model.jacobian(st.q, model.task_frame, 3), model.act_idx, K_a,
                                  model.tau_lim, model.jacobian(st.q, model.support_frame, 3))
    p_c = model.placement(st.q, model.support_frame).translation
    p_e = model.placement(st.q, model.task_frame).translation
    return st, maps, p_c, p_e


def closed_loop(model, st, maps, p_c, p_e, f_d, steps, K_I=10.0, disturbance=None, wall_k=5e4):
    cp = ContactParams()
    support = PoseSpring.preloaded(cp, p_c, F_C)
    wall = PoseSpring.preloaded(ContactParams(wall_k, 500.0 * np.sqrt(wall_k / 5e4)), p_e, F_E)
    ctrl = build_controller(model, st, maps, F_E, p_e, ControllerGains(K_I=K_I))
    run = simulate(model, st.q, np.zeros(model.nv), DT, steps, ctrl, support, wall, f_d, model.spec.B_f,
                   disturbance=disturbance)
    return run, support, wall, cp


TINY_K_A = np.diag([300.0, 400.0, 500.0, 600.0, 700.0, 800.0])


def test_energy_is_conserved_without_damping_and_control():
    """Dual Panda, gravity off, base springs K_f, random velocities, no contact: semi-implicit
    Euler keeps the energy error small and first order in h (no drift beyond it)."""
    model = RobotModel(read_robot_spec(ROBOTS / "dual_panda.yaml"))
    model.model.gravity.linear[:] = 0.0
    q0 = 0.5 * (model.q_lower + model.q_upper)
    q0[model.flex_idx] = 0.02
    v0 = 0.1 * np.random.default_rng(0).uniform(-1.0, 1.0, model.nv)
    spread = {}
    for h in (1e-3, 5e-4):
        run = simulate(model, q0, v0, h, int(round(2.0 / h)), record_every=1)
        assert not run.diverged
        spread[h] = np.abs(run.energy - run.energy[0]).max()
    E0 = mechanical_energy(model, q0, v0)
    assert spread[1e-3] < 0.01 * E0
    assert 1.6 < spread[1e-3] / spread[5e-4] < 2.5


def test_comes_to_rest_at_the_static_equilibrium_with_damping(tiny, make_equilibrium_state):
    """Tiny robot, joint-space impedance (3.9) only, base damping B_f, no contact: at rest
    g(q) + K_f q_f = S_a (tau_a* - K_a (q_a - q_a*))."""
    st, maps, _, p_e = setup(tiny, make_equilibrium_state, TINY_K_A)
    ctrl = build_controller(tiny, st, maps, F_E, p_e, ControllerGains(wrench_feedback=False))
    q0 = st.q + np.array([0.01, 0.02, -0.01, 0.03, 0.0, 0.01, -0.02])
    run = simulate(tiny, q0, np.zeros(tiny.nv), DT, 8000, ctrl, B_f=tiny.spec.B_f, record_every=50)
    q, v = run.q[-1], run.v[-1]
    assert np.abs(v).max() < 1e-6
    tau_a = st.tau_a - st.K_a @ (q[tiny.act_idx] - st.q[tiny.act_idx])
    r = tiny.static_torque(q, [])
    r[tiny.act_idx] -= tau_a
    assert np.abs(r).max() < 1e-5
    # without the wrenches the rest point is not q*: the test sees a real motion
    assert np.abs(q - st.q).max() > 1e-3


def test_static_hold_reproduces_the_nonlinear_equilibrium(tiny, make_equilibrium_state):
    """Hold a vertex wrench; at rest the simulated f_c and tau_a equal the nonlinear (E) solve
    with the same contact compliance and the controller's tau' range."""
    st, maps, p_c, p_e = setup(tiny, make_equilibrium_state, TINY_K_A)
    df = np.array([5.0, -5.0, 5.0])
    t = np.arange(3000) * DT
    f_d = F_E + np.minimum(t / 0.5, 1.0)[:, None] * df
    run, support, wall, cp = closed_loop(tiny, st, maps, p_c, p_e, f_d, 3000)
    C = np.eye(3) / cp.stiffness
    hold = Hold(support.anchor, wall.anchor, np.eye(3), np.eye(3), C, C)
    eq = solve_with_continuation(tiny, st, F_E, F_E + df, hold=hold, closure="controller", P=feedback_map(maps))
    assert eq.converged
    np.testing.assert_allclose(run.f_e[-1], F_E + df, atol=1e-6)
    np.testing.assert_allclose(run.f_c[-1], eq.f_c, atol=1e-6)
    np.testing.assert_allclose(run.tau_cmd[-1], eq.tau_a, atol=1e-6)
    # and the rigid least-effort solve of the verify check agrees to the wall compliance
    rigid = solve_with_continuation(tiny, st, F_E, F_E + df)
    assert np.abs(run.f_c[-1] - rigid.f_c).max() < 0.01


@pytest.mark.parametrize("wall_k", [5e4, 2e3])
def test_pi_loop_converges_at_rate_K_I_and_removes_a_constant_disturbance(tiny, make_equilibrium_state, wall_k):
    """(3.31) holds whatever the wall stiffness [N/m]: the K_e dxi_e term of (3.30) cancels
    the robot's own task stiffness."""
    st, maps, p_c, p_e = setup(tiny, make_equilibrium_state, TINY_K_A)
    dist = np.zeros(tiny.nv)
    dist[tiny.act_idx] = [2.0, -3.0, 1.0, 4.0, -2.0, 3.0]
    f_d = np.tile(F_E + np.array([5.0, 2.0, -3.0]), (2000, 1))
    err = {}
    for K_I in (0.0, 10.0):
        run = closed_loop(tiny, st, maps, p_c, p_e, f_d, 2000, K_I=K_I, disturbance=dist, wall_k=wall_k)[0]
        err[K_I] = np.abs(run.f_e - run.f_d).max(axis=1)
    assert err[0.0][-1] > 1.0                # the disturbance matters without the integral
    assert err[10.0][-1] < 1e-6              # the integral removes it
    rate = np.log(err[10.0][50] / err[10.0][100]) / 0.5   # samples every 10 ms
    assert rate == pytest.approx(10.0, rel=0.15)          # (3.31): e' = -K_I e


def test_dual_panda_short_hold_smoke(dual_panda, make_equilibrium_state):
    q = np.zeros(dual_panda.nv)
    q[dual_panda.act_idx[:7]] = PANDA_READY
    q[dual_panda.act_idx[7:]] = PANDA_READY
    K_a = np.diag(np.r_[[87.0] * 4, [12.0] * 3, [87.0] * 4, [12.0] * 3])
    st, maps, p_c, p_e = setup(dual_panda, make_equilibrium_state, K_a, q)
    df = np.array([8.0, -3.0, 4.0])
    steps = 6000
    t = np.arange(steps) * DT
    f_d = F_E + np.minimum(t / 0.5, 1.0)[:, None] * df
    t0 = time.perf_counter()
    run, support, wall, cp = closed_loop(dual_panda, st, maps, p_c, p_e, f_d, steps)
    assert time.perf_counter() - t0 < 15.0
    assert not run.diverged
    np.testing.assert_allclose(run.f_e[-1], F_E + df, atol=0.02)
    C = np.eye(3) / cp.stiffness
    hold = Hold(support.anchor, wall.anchor, np.eye(3), np.eye(3), C, C)
    eq = solve_with_continuation(dual_panda, st, F_E, F_E + df, hold=hold, closure="controller",
                                 P=feedback_map(maps))
    assert np.abs(run.f_c[-1] - eq.f_c).max() < 0.1
    assert np.abs(run.tau_cmd[-1] - eq.tau_a).max() < 0.05
    assert run.peak_utilization.max() < 1.0


def test_friction_contact_sticks_then_slides_at_mu_f_n():
    c = CoulombSpring(ContactParams(1e4, 0.0), np.array([-1.0, 0.0, 0.0]), 0.5, np.zeros(3))
    v = np.zeros(3)
    f = c.force(np.array([-0.002, 0.0005, 0.0]), v)   # f_n = 20 N, k d_t = 5 N < 10 N: stick
    np.testing.assert_allclose(f, [-20.0, 5.0, 0.0])
    assert not c.slipping and c.slip == 0.0
    f = c.force(np.array([-0.002, 0.0030, 0.0]), v)   # k d_t = 30 N > mu f_n = 10 N: slide
    np.testing.assert_allclose(f, [-20.0, 10.0, 0.0])
    assert c.slipping and c.slip == pytest.approx(0.0030 - 10.0 / 1e4)
    f = c.force(np.array([-0.002, 0.0025, 0.0]), v)   # back by 0.5 mm: sticks at the new anchor
    np.testing.assert_allclose(f, [-20.0, 5.0, 0.0])
    assert not c.slipping
    assert c.friction_ratio(f) == pytest.approx(0.5)
    f = c.force(np.array([0.001, 0.0, 0.0]), v)       # pulled off the surface: no force
    np.testing.assert_allclose(f, 0.0)
    assert not c.in_contact


def test_preloaded_spring_gives_the_nominal_force_at_the_nominal_point():
    s = PoseSpring.preloaded(ContactParams(5e4, 500.0), np.array([1.0, 2.0, 3.0]), np.array([10.0, -4.0, 2.0]))
    np.testing.assert_allclose(s.force(np.array([1.0, 2.0, 3.0]), np.zeros(3)), [10.0, -4.0, 2.0])
    np.testing.assert_allclose(s.force(np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 0.01])), [10.0, -4.0, 7.0])


def test_trajectories_visit_every_vertex_inside_the_set():
    nominal = np.array([10.0, 0.0, 0.0])
    ring = np.array([[40.0, 10 * np.cos(a), 10 * np.sin(a)] for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)])
    V = np.vstack([nominal, nominal, nominal + ring])          # a repeated nominal, as simplex sets have
    tour = vertex_tour(V, nominal, ramp=1.0, hold=0.5, settle=0.5)
    assert [lab for lab in tour.labels if lab.startswith("vertex")][::2] == [f"vertex {i}" for i in range(2, 8)]
    assert tour.duration == pytest.approx(0.5 + 7 * 1.5)
    np.testing.assert_allclose(tour.wrenches[-1], nominal)
    hull = ConvexHull(V)
    f = tour.sample(np.linspace(0, tour.duration, 2001))
    assert np.all(f @ hull.equations[:, :-1].T + hull.equations[:, -1] <= 1e-9)
    np.testing.assert_allclose(largest_push(V, nominal), [50.0, 0.0, 0.0], atol=1e-9)
    drill = drilling_ramp(V, nominal, ramp=3.0, hold=1.0)
    np.testing.assert_allclose(drill.sample(np.array([0.5 + 1.5]))[0], [30.0, 0.0, 0.0])
    assert tour.then(drill).duration == pytest.approx(tour.duration + drill.duration)


def test_preloaded_6d_spring_gives_the_nominal_wrench_and_a_rotational_stiffness():
    """A 6-row pose spring: the nominal wrench at the nominal pose, ``k_r`` times a small rotation."""
    p0, R0 = np.array([0.3, -0.2, 1.0]), pin.rpy.rpyToMatrix(0.3, -0.2, 0.5)
    w0 = np.array([10.0, -4.0, 2.0, 0.5, -0.3, 0.2])
    cp = ContactParams(5e4, 500.0, 400.0, 4.0)
    s = PoseSpring.preloaded(cp, p0, w0, R0)
    np.testing.assert_allclose(s.wrench(pin.SE3(R0, p0), np.zeros(6)), w0, atol=1e-12)
    dR = pin.exp3(np.array([0.0, 0.0, 1e-3]))                  # 1 mrad about world z
    w = s.wrench(pin.SE3(dR @ R0, p0), np.r_[0, 0, 0, 0, 0, 0.01])
    # to first order in the rotation (the BCH cross term n0 x dtheta / 2 is ~3e-4 N m)
    np.testing.assert_allclose(w[3:] - w0[3:], [0.0, 0.0, 400.0 * 1e-3 + 4.0 * 0.01], atol=5e-4)
    np.testing.assert_allclose(w[:3], w0[:3], atol=1e-12)


def test_6d_task_on_a_6_row_grip_holds_the_nonlinear_equilibrium(dual_panda, make_equilibrium_state):
    """The pipe-grasp task (6-D task wrench, 6-row grip), from an exact equilibrium of the dual
    Panda: ramp to a vertex with moments and hold it. The PI loop (3.30) brings the tool
    wrench to the vertex on every row, and the rest state is the nonlinear (E) solve with the
    same 6-D support and wall compliances and the controller's tau' range: the moments are
    applied on the right frames, with the right signs."""
    task, _ = load_task(ROOT / "tasks" / "extra" / "pipe_grasp_6d.yaml")
    q = np.zeros(dual_panda.nv)
    q[dual_panda.act_idx] = np.r_[PANDA_READY, PANDA_READY]
    f_e0 = task.wrench_set.nominal
    K_a = np.diag(np.r_[[87.0] * 4, [12.0] * 3, [87.0] * 4, [12.0] * 3])
    st = make_equilibrium_state(dual_panda, q, -f_e0, f_e0, K_a)
    plan = VerifyPlan.of_state(task, dual_panda, st)
    v = f_e0 + np.array([5.0, -4.0, 3.0, 0.4, -0.3, 0.2])       # inside the box of the task
    traj = WrenchTrajectory(np.array([0.0, 0.1, 0.6, 6.0]), np.array([f_e0, f_e0, v, v]),
                            ("nominal", "nominal", "vertex", "vertex"))
    options = SimulationOptions()
    res = simulate_plan(plan, options, traj)
    run = res.run
    assert not run.diverged and run.f_e.shape[1] == 6 and run.f_c.shape[1] == 6
    np.testing.assert_allclose(run.f_e[-1], v, atol=1e-3)
    support, wall, _ = build_contacts(plan, options)
    C = options.support.compliance(6)
    hold = Hold(support.anchor, wall.anchor, support.R_anchor, wall.R_anchor, C, C)
    eq = solve_with_continuation(dual_panda, st, f_e0, v, hold=hold, closure="controller",
                                 P=feedback_map(plan.analysis.maps))
    assert eq.converged
    np.testing.assert_allclose(run.f_c[-1], eq.f_c, atol=2e-3)
    np.testing.assert_allclose(run.tau_cmd[-1], eq.tau_a, atol=2e-3)
    assert np.abs(eq.f_c[3:] - st.f_c[3:]).max() > 0.1          # the grip moments really changed
    s = res.summary
    assert s.error_units == ("N",) * 3 + ("N m",) * 3 and s.max_contact_moment > 0.0


def test_reference_prefilter_is_a_monotone_unit_gain_filter(tiny, make_equilibrium_state):
    """A step of f_e^d: the prefiltered reference moves monotonically to it (a weighted mean
    of past references, so it never leaves a convex set holding them), and (1 + w t) e^(-w t)
    is what is left of the step after t."""
    st, maps, _, p_e = setup(tiny, make_equilibrium_state, TINY_K_A)
    ctrl = build_controller(tiny, st, maps, F_E, p_e, ControllerGains(reference_bandwidth=10.0))
    step = F_E + np.array([5.0, -3.0, 1.0])
    r = np.array([ctrl.filter_reference(step, 1e-4).copy() for _ in range(10000)])   # 1 s
    d = np.diff(r, axis=0) * np.sign(step - F_E)
    assert np.all(d >= -1e-12)                                     # monotone: no overshoot
    left = (step - r[999]) / (step - F_E)                          # after 0.1 s
    np.testing.assert_allclose(left, 2.0 * np.exp(-1.0), rtol=2e-3)
    assert np.abs(r[-1] - step).max() < 1e-3 * 5.0
    off = build_controller(tiny, st, maps, F_E, p_e, ControllerGains(reference_bandwidth=0.0))
    np.testing.assert_array_equal(off.filter_reference(step, 1e-3), step)


# friction_I's optimised plan as the solve of commit 2c31af6 wrote it (little preload: f_n =
# 10.4 N, mu f_n = 3.1 N at the apex f_e = 0); K_a is diagonal.
FRICTION_I_2C31AF6 = dict(
    q=[-0.01118078067467671, 0.013659751511686184, -0.010057933231906084, 0.008155180605433519,
       0.5473317426499777, -0.7898991372193155, -0.5301477158543261, -2.6310064368721857, 1.3495359132163602,
       2.9580337971396493, 0.5891404934642192, 0.6938142907092674, -0.5842940959796953, -0.48492853442937806,
       -2.4566687302664123, 0.9291114917428134, 3.355758961079306, -0.12594905999722616],
    tau_a=[0.7618034024283826, 0.5047848597318974, 9.478257580390736, 22.384417798158434, -2.214037679493333,
           0.27474265914084844, -0.002499050310985885, -0.4257547259508924, -7.896420099923922, 7.095543860230896,
           21.41704531650067, -2.1322013675788436, 1.326320306338138, -0.030726404309570448],
    f_c=[-10.441438431368844, -1.6496975498418272e-05, -3.564631288569387e-05],
    K_a=[87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0, 87.0, 87.0, 87.0, 87.0, 12.0, 45.70040632993293, 12.0],
)


def test_prefilter_keeps_friction_I_from_slipping_on_the_return_to_the_apex(dual_panda):
    """Issue 11 item 4: the lateral leg (vertex 5 -> 6, f_y from -10 to +10 N in 1 s) sets the
    flexible base swinging; the return to the apex, where mu f_n is only 3.1 N, then slips.
    The dynamic support-slack loss of the summary sees it: the whole 3.1 N of friction slack
    at the apex, more than the task's 2 N contact margin. Through the reference prefilter
    the same tour, plan and slip check hold."""
    task, _ = load_task(ROOT / "tasks" / "friction_I.yaml")
    d = FRICTION_I_2C31AF6
    st = State(d["q"], d["tau_a"], d["f_c"], np.diag(d["K_a"]))
    plan = VerifyPlan.of_state(task, dual_panda, st)
    assert plan.verdict.accepted and plan.analysis.check.fits
    V = task.wrench_set.vertices
    np.testing.assert_allclose(V[[5, 6]], [[40.0, -10.0, 0.0], [40.0, 10.0, 0.0]])
    tour = vertex_tour(V[[5, 6]], task.wrench_set.nominal)
    raw = simulate_plan(plan, SimulationOptions(), tour).summary           # default: no prefilter
    assert raw.max_slip_mm > 0.5 and any("slipped" in p for p in raw.problems)
    assert [leg["to"] for leg in raw.legs if leg["slip_mm"] > 0.1] == ["nominal"]
    apex_slack = float(task.contact.slacks(st.f_c)[0, 0])                 # mu f_n - |f_t| at f_e* [N]
    assert apex_slack == pytest.approx(0.3 * 10.4414, abs=1e-3)
    assert raw.contact_slack_loss == pytest.approx(apex_slack, abs=0.05) and raw.contact_slack_loss > 2.0
    smooth = simulate_plan(plan, SimulationOptions(gains=ControllerGains(reference_bandwidth=10.0)), tour).summary
    assert smooth.passed and smooth.max_slip_mm == 0.0, smooth.problems
    assert max(smooth.rms_reference_error) < 0.5               # the loop still tracks its reference [N]
