"""Closed-loop simulation (wrenchplan/verify/dynamics.py, contact_model.py, controller.py,
trajectory.py): energy, rest, static hold vs (E), the PI loop (3.31), stick/slip."""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.model import RobotModel
from wrenchplan.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.verify.contact_model import ContactParams, FrictionContact, SpringContact
from wrenchplan.verify.controller import ControllerGains, build_controller, feedback_map
from wrenchplan.verify.dynamics import mechanical_energy, simulate
from wrenchplan.verify.nonlinear_static import Hold, solve_with_continuation
from wrenchplan.verify.trajectory import drilling_ramp, largest_push, vertex_tour

from conftest import PANDA_READY, ROBOTS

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
    support = SpringContact.preloaded(cp, p_c, F_C)
    wall = SpringContact.preloaded(ContactParams(wall_k, 500.0 * np.sqrt(wall_k / 5e4)), p_e, F_E)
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
    c = FrictionContact(ContactParams(1e4, 0.0), np.array([-1.0, 0.0, 0.0]), 0.5, np.zeros(3))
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
    s = SpringContact.preloaded(ContactParams(5e4, 500.0), np.array([1.0, 2.0, 3.0]), np.array([10.0, -4.0, 2.0]))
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
