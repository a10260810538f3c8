"""Hand computation on the tiny all-prismatic robot (robots/tiny.yaml).

Joints q = [flex_x, l_x, l_y, l_z, r_x, r_y, r_z]; every Jacobian is constant
(J_c: x <- flex_x + l_x, y <- l_y, z <- l_z; J_e: x <- flex_x + r_x, y <- r_y, z <- r_z)
and gravity is constant, so K_geo = 0 and Kbar = diag(k_f, K_a).

Derivation of the maps (support held J_c dq = 0, tool held J_e dq = 0):
  dq_l_y = dq_l_z = dq_r_y = dq_r_z = 0, and with s = dq_f: dq_l_x = dq_r_x = -s.
  Rows of  Kbar dq + J_c^T df_c + J_e^T df_e = S_a tau':
    flex_x:  k_f s + df_cx + df_ex = 0            -> df_cx = -df_ex - k_f s
    l_x:    -K_lx s + df_cx = tau'_lx             -> tau'_lx = -df_ex - a s,   a = k_f + K_lx
    l_y,l_z: df_cy = tau'_ly, df_cz = tau'_lz     -> least effort: tau'_l{y,z} = df_c{y,z} = 0
    r_x:    -K_rx s + df_ex = tau'_rx             -> tau'_rx = df_ex - b s,    b = K_rx
    r_y,r_z: df_e{y,z} = tau'_r{y,z}
  Minimising tau'^T D^-1 tau' over s (D = diag(tau_lim), d1 = tau_lim[l_x], d2 = tau_lim[r_x]):
    d/ds [(df_ex + a s)^2/d1 + (df_ex - b s)^2/d2] = 0
    -> s (a^2/d1 + b^2/d2) = df_ex (b/d2 - a/d1)  ->  s = c df_ex,
       c = (b/d2 - a/d1) / (a^2/d1 + b^2/d2).
  Hence df_cx = -(1 + k_f c) df_ex =: -gamma df_ex, and with tau_a = tau_a* - K_a dq_a + tau':
    tau_l_x - tau_l_x* = K_lx s + tau'_lx = -gamma df_ex   (= df_cx, as (E) requires),
    tau_r - tau_r* = df_e exactly (prismatic Cartesian arm), tau_l_{y,z} unchanged.
  gamma = (a K_lx/d1 + b (b + k_f)/d2) / (a^2/d1 + b^2/d2) > 0 always.
  Task compliance (tau' = 0): the base is held by k_f in parallel with K_lx, in series with
  K_rx at the tool: Lambda = diag(1/a + 1/b, 1/K_ry, 1/K_rz).
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from wrenchplan.statics.analysis import analyze_state, polytopes_of
from wrenchplan.api import load_task as load_task_and_model
from wrenchplan.errors import NumericalError
from wrenchplan.model import RobotModel
from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness
from wrenchplan.spec.task_spec import Margins
from wrenchplan.statics.wrench_set import box_set

from conftest import TINY_TASK, equilibrium_state

K_F = 2000.0
G_Z = 0.5 * 9.81  # one 0.5 kg link above each z joint
F_E0 = np.array([10.0, 0.0, 0.0])
F_C0 = -F_E0  # the flexible row of (E) at q_f = 0: f_c_x + f_e_x = 0

K_A_SETS = {
    "soft_right": np.array([300.0, 400.0, 500.0, 600.0, 700.0, 800.0]),   # gamma < 1: r_x binds
    "stiff_right": np.array([300.0, 400.0, 500.0, 5000.0, 700.0, 800.0]),  # gamma > 1: l_x binds
}
# torque (force) limit overrides [N]: None = URDF +/-100 N
LIMITS = {
    "urdf": None,
    "asym": {"l_x": (-60.0, 80.0), "r_x": (-90.0, 110.0), "r_z": (-50.0, 70.0)},
}


@pytest.fixture(scope="module")
def task_and_models():
    task, tiny = load_task_and_model(TINY_TASK)
    models = {"urdf": tiny}
    models["asym"] = RobotModel(dataclasses.replace(tiny.spec, torque_limits=LIMITS["asym"]))
    return task, models


def _limits(model):
    names = model.spec.actuated_joints
    return {n: (model.tau_min[k], model.tau_max[k]) for k, n in enumerate(names)}


def hand(model, K_a_diag):
    """Hand values: gamma, B_tau, B_c, Lambda, tau_a*."""
    lim = _limits(model)
    d1 = 0.5 * (lim["l_x"][1] - lim["l_x"][0])
    d2 = 0.5 * (lim["r_x"][1] - lim["r_x"][0])
    K_lx, K_rx = K_a_diag[0], K_a_diag[3]
    a, b = K_F + K_lx, K_rx
    c = (b / d2 - a / d1) / (a ** 2 / d1 + b ** 2 / d2)
    gamma = 1.0 + K_F * c
    assert gamma == pytest.approx((a * K_lx / d1 + b * (b + K_F) / d2) / (a ** 2 / d1 + b ** 2 / d2), rel=1e-12)
    B_tau = np.zeros((6, 3))
    B_tau[0, 0] = -gamma
    B_tau[3:, :] = np.eye(3)
    B_c = np.zeros((3, 3))
    B_c[0, 0] = -gamma
    Lam = np.diag([1.0 / a + 1.0 / b, 1.0 / K_a_diag[4], 1.0 / K_a_diag[5]])
    tau0 = np.array([F_C0[0], 0.0, G_Z, F_E0[0], 0.0, G_Z])
    return gamma, B_tau, B_c, Lam, tau0


def _state(model, K_a_diag):
    return equilibrium_state(model, np.zeros(7), F_C0, F_E0, np.diag(K_a_diag))


PARAMS = [(lk, kk) for lk in LIMITS for kk in K_A_SETS]


@pytest.mark.parametrize("limits,kset", PARAMS)
def test_maps_by_hand(task_and_models, limits, kset):
    task, models = task_and_models
    model = models[limits]
    K_a = K_A_SETS[kset]
    gamma, B_tau, B_c, Lam, tau0 = hand(model, K_a)
    state = _state(model, K_a)
    np.testing.assert_allclose(state.q, 0.0, atol=1e-14)
    np.testing.assert_allclose(state.tau_a, tau0, atol=1e-12)
    a = analyze_state(model, task, state)
    np.testing.assert_allclose(a.equilibrium_residual, 0.0, atol=1e-12)
    np.testing.assert_allclose(a.K_geo.total, 0.0, atol=1e-12)
    np.testing.assert_allclose(a.maps.Kbar, np.diag(np.concatenate([[K_F], K_a])), atol=1e-12)
    np.testing.assert_allclose(a.maps.B_tau, B_tau, atol=1e-12)
    np.testing.assert_allclose(a.maps.B_c, B_c, atol=1e-12)
    np.testing.assert_allclose(a.maps.Lambda, Lam, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(a.maps.K_e, np.linalg.inv(Lam), rtol=1e-10)
    # random df_e: right arm forces = tau_r* + df_e, left y,z unchanged, df_c_x = -gamma df_e_x
    rng = np.random.default_rng(7)
    for df in rng.normal(size=(4, 3)) * 20:
        tau = state.tau_a + a.maps.B_tau @ df
        np.testing.assert_allclose(tau[3:], tau0[3:] + df, atol=1e-12)
        np.testing.assert_allclose(tau[1:3], tau0[1:3], atol=1e-12)
        dfc = a.maps.B_c @ df
        assert dfc[0] == pytest.approx(-gamma * df[0], abs=1e-12)
        np.testing.assert_allclose(dfc[1:], 0.0, atol=1e-12)


def test_gamma_regimes(task_and_models):
    _, models = task_and_models
    assert hand(models["urdf"], K_A_SETS["soft_right"])[0] < 1.0
    assert hand(models["urdf"], K_A_SETS["stiff_right"])[0] > 1.0


def test_maps_without_contact_by_hand(task_and_models):
    """No support contact: the base moves s = -df_ex/k_f, the left arm is not used at all,
    the right arm still carries df_e, and Lambda_xx = 1/k_f + 1/K_rx."""
    task, models = task_and_models
    model = models["urdf"]
    K_a = K_A_SETS["soft_right"]
    state = _state(model, K_a)
    a = analyze_state(model, task, state, with_contact=False)
    B = np.zeros((6, 3))
    B[3:] = np.eye(3)
    np.testing.assert_allclose(a.maps.B_tau, B, atol=1e-12)
    assert a.maps.B_c is None
    np.testing.assert_allclose(a.maps.Lambda, np.diag([1 / K_F + 1 / K_a[3], 1 / K_a[4], 1 / K_a[5]]), rtol=1e-12)
    np.testing.assert_allclose(a.maps.B_q[:, 0], [-1 / K_F, 0, 0, 0, 1 / K_F, 0, 0], atol=1e-15)


def test_six_row_task_is_unreachable_on_tiny(task_and_models):
    """A prismatic robot cannot exert moments: S D S^T is singular for a 6-row task."""
    _, models = task_and_models
    model = models["urdf"]
    q = np.zeros(7)
    K_a = np.diag(K_A_SETS["soft_right"])
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(K_a), np.zeros((7, 7)))
    with pytest.raises(NumericalError):
        compute_stiffness_maps(Kbar, model.jacobian(q, model.task_frame, 6), model.act_idx, K_a,
                               model.tau_lim, model.jacobian(q, model.support_frame, 3))


def _box_corners(lo, hi):
    return np.array(list(itertools.product(*zip(lo, hi))))


def _same_vertex_sets(V, W, tol):
    V, W = np.atleast_2d(V), np.atleast_2d(W)
    dVW = np.linalg.norm(V[:, None, :] - W[None, :, :], axis=2)
    return dVW.min(axis=1).max() <= tol and dVW.min(axis=0).max() <= tol


def hand_sets(model, K_a, alpha):
    """Hand boxes [lo, hi] of W_e^tau, W_e^c (x only; None = unbounded) and W_e."""
    gamma, *_ = hand(model, K_a)
    lim = _limits(model)
    lo_l, hi_l = lim["l_x"]
    t_lx0 = F_C0[0]
    # tau_lx = t_lx0 - gamma df_x in [lo_l, hi_l]
    dx_l = (-(hi_l - t_lx0) / gamma, -(lo_l - t_lx0) / gamma)
    x_tau = (max(lim["r_x"][0], F_E0[0] + dx_l[0]), min(lim["r_x"][1], F_E0[0] + dx_l[1]))
    y_tau = lim["r_y"]
    z_tau = (lim["r_z"][0] - G_Z, lim["r_z"][1] - G_Z)
    # f_c_x = F_C0_x - gamma df_x in [-alpha, alpha]
    dx_c = (-(alpha - F_C0[0]) / gamma, (alpha + F_C0[0]) / gamma)
    x_c = (F_E0[0] + dx_c[0], F_E0[0] + dx_c[1])
    return (np.array([x_tau[0], y_tau[0], z_tau[0]]), np.array([x_tau[1], y_tau[1], z_tau[1]])), x_c


@pytest.mark.parametrize("limits,kset", PARAMS)
@pytest.mark.parametrize("alpha", (50.0, 25.0))
def test_wrench_polytopes_by_hand(task_and_models, limits, kset, alpha):
    task, models = task_and_models
    model = models[limits]
    K_a = K_A_SETS[kset]
    task = dataclasses.replace(task, contact=dataclasses.replace(task.contact, alpha=alpha))
    state = _state(model, K_a)
    an = analyze_state(model, task, state)
    clip_lo, clip_hi = F_E0 - 1000.0, F_E0 + 1000.0  # far outside every bounded face
    polys = polytopes_of(model, task, state, an, clip=(clip_lo, clip_hi))
    (t_lo, t_hi), (cx_lo, cx_hi) = hand_sets(model, K_a, alpha)
    scale = 1e-7 * 1000.0
    # W_e^tau: a box, bounded by the limits alone (does not touch the clip box)
    assert _same_vertex_sets(polys.torque.vertices, _box_corners(t_lo, t_hi), scale)
    assert not polys.touches_clip(polys.torque)
    assert polys.torque.volume == pytest.approx(np.prod(t_hi - t_lo), rel=1e-9)
    # W_e^c: bounded in x only; y and z run to the clip box
    c_lo = np.array([cx_lo, clip_lo[1], clip_lo[2]])
    c_hi = np.array([cx_hi, clip_hi[1], clip_hi[2]])
    assert _same_vertex_sets(polys.contact.vertices, _box_corners(c_lo, c_hi), scale)
    assert polys.touches_clip(polys.contact)
    # W_e = W_e^tau n W_e^c
    f_lo = np.array([max(t_lo[0], cx_lo), t_lo[1], t_lo[2]])
    f_hi = np.array([min(t_hi[0], cx_hi), t_hi[1], t_hi[2]])
    assert _same_vertex_sets(polys.feasible.vertices, _box_corners(f_lo, f_hi), scale)
    # the desired box: f_e* +/- 5
    assert _same_vertex_sets(polys.desired.vertices, _box_corners(F_E0 - 5, F_E0 + 5), 1e-12)
    assert polys.coverage() == pytest.approx(1.0, abs=1e-12)


def hand_slacks(model, K_a, alpha, vertices, margins=Margins()):
    gamma, B_tau, B_c, _, tau0 = hand(model, K_a)
    mt, mc, eps = margins.torque, margins.contact, margins.wrench_ball
    rows = []
    for v in vertices:
        df = v - F_E0
        tau = np.array([tau0[0] - gamma * df[0], tau0[1], tau0[2],
                        tau0[3] + df[0], tau0[4] + df[1], tau0[5] + df[2]])
        row_norm = np.array([gamma, 0, 0, 1, 1, 1])
        s = []
        for k, name in enumerate(model.spec.actuated_joints):
            s += [model.tau_max[k] - mt - tau[k] - eps * row_norm[k],
                  tau[k] - model.tau_min[k] - mt - eps * row_norm[k]]
        f_c = np.array([F_C0[0] - gamma * df[0], 0.0, 0.0])
        cnorm = np.array([gamma, 0, 0])
        for j in range(3):
            s += [alpha - mc - f_c[j] - eps * cnorm[j], alpha - mc + f_c[j] - eps * cnorm[j]]
        rows.append(s)
    return np.array(rows)


EXPECTED_NAMES = tuple(
    [f"tau[{j}] {side}" for j in ("l_x", "l_y", "l_z", "r_x", "r_y", "r_z") for side in ("upper", "lower")]
    + [f"f_c[{a}] {side}" for a in ("fx", "fy", "fz") for side in ("upper", "lower")]
)


@pytest.mark.parametrize("limits,kset", PARAMS)
@pytest.mark.parametrize("margins", (Margins(), Margins(torque=3.0, contact=2.0, wrench_ball=1.5)))
def test_slack_table_by_hand(task_and_models, limits, kset, margins):
    task, models = task_and_models
    model = models[limits]
    K_a = K_A_SETS[kset]
    task = dataclasses.replace(task, margins=margins)
    state = _state(model, K_a)
    chk = analyze_state(model, task, state).check
    assert chk.names == EXPECTED_NAMES
    V = box_set(F_E0, np.array([5.0, 5.0, 5.0])).vertices
    np.testing.assert_allclose(chk.vertices, V, atol=0)
    expected = hand_slacks(model, K_a, task.contact.alpha, V, margins)
    np.testing.assert_allclose(chk.slacks, expected, atol=1e-9)
    assert chk.min_slack == pytest.approx(expected.min(), abs=1e-9)
    assert chk.fits == bool(expected.min() >= 0)
    b = chk.binding
    assert b["slack"] == pytest.approx(expected.min(), abs=1e-9)
    assert expected[b["vertex"], EXPECTED_NAMES.index(b["constraint"])] == pytest.approx(expected.min(), abs=1e-9)


def test_infeasible_contact_by_hand(task_and_models):
    """alpha = 11 N: the four vertices with f_e_x = 15 N need f_c_x = -10 - 5 gamma < -11 N."""
    task, models = task_and_models
    model = models["urdf"]
    K_a = K_A_SETS["soft_right"]
    gamma = hand(model, K_a)[0]
    task = dataclasses.replace(task, contact=dataclasses.replace(task.contact, alpha=11.0))
    chk = analyze_state(model, task, _state(model, K_a)).check
    assert not chk.fits
    viol = chk.violations()
    assert {(r["vertex"], r["constraint"]) for r in viol} == {(i, "f_c[fx] lower") for i in (4, 5, 6, 7)}
    for r in viol:
        assert r["slack"] == pytest.approx(11.0 - 10.0 - 5.0 * gamma, abs=1e-9)
    assert chk.min_slack_by_kind()["torque"] > 0


def test_torque_units_of_prismatic_joints_are_newtons(task_and_models):
    """tiny's actuated joints are prismatic: their limits and slacks are forces [N]."""
    task, models = task_and_models
    model = models["urdf"]
    assert model.torque_units == ("N",) * 6
    chk = analyze_state(model, task, _state(model, K_A_SETS["soft_right"])).check
    assert chk.units == ("N",) * len(chk.names)
