"""The analysis of one state (wrenchplan/statics/analysis.py) against independent values
(issue 27): the torque-limit ratio of ``torque_overload`` by a hand loop over asymmetric
limits, the limit texts of ``limit_violations`` a hair inside and outside each bound, the
user-facing texts of ``_problems_before_maps`` at their thresholds, ``linearize`` against
central finite differences of (E) and the world Jacobians, and every field of
``analyze_state`` recomputed on its own, also on the ill-conditioned path (a state rejected
for problems of its own whose maps are taken without the condition test).

docs/method.md, "The model: quasi-static equilibrium (E)" and "The stiffness analysis under
the support contact (3.12-3.28)"; thesis (3.7), (3.8) for the limits, (3.15), (3.16) for
``Kbar`` and ``K_geo``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wrenchplan.api import load_task as load_task_and_model
from wrenchplan.errors import NumericalError
from wrenchplan.model import RobotModel
from wrenchplan.spec.task_spec import Margins
from wrenchplan.state import State
from wrenchplan.statics.analysis import (RESIDUAL_TOL, _problems_before_maps, analyze_state, limit_violations,
                                         linearize, torque_overload)
from wrenchplan.statics.feasibility import check_response
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.statics.stiffness import compute_stiffness_maps

from conftest import PANDA_READY, TINY_STATE, TINY_TASK, equilibrium_state
from finite_differences import central_jacobian as _fd

K_F_TINY = 2000.0
G_Z = 0.5 * 9.81
# tiny's torque (force) limits with every kind of asymmetry; l_y's half range (0.4 N) is
# below 1 N, r_y and l_z keep the URDF's symmetric +/-100 N
ASYM_TAU = {"l_x": (-60.0, 80.0), "l_y": (-0.2, 0.6), "r_x": (-90.0, 110.0), "r_z": (-50.0, 70.0)}
ASYM_Q = {"l_x": (-0.3, 0.4), "r_z": (-0.45, 0.2)}
# an active stiffness whose Kbar = diag(k_f, K_a) has condition number 2000 / 1e-12 = 2e15
# (> 1e13, the condition test of compute_stiffness_maps) but is not singular
ILL_K_A = np.array([300.0, 400.0, 500.0, 600.0, 700.0, 1e-12])


@pytest.fixture(scope="module")
def tiny_setup():
    task, tiny = load_task_and_model(TINY_TASK)
    asym = RobotModel(dataclasses.replace(tiny.spec, torque_limits=ASYM_TAU, position_limits=ASYM_Q))
    return task, tiny, asym


def _tiny_state(**kw) -> State:
    s = {k: np.array(v, dtype=float) for k, v in TINY_STATE.items()}
    s["K_a"] = np.diag(s["K_a"])
    s.update({k: np.array(v, dtype=float) for k, v in kw.items()})
    return State(s["q"], s["tau_a"], s["f_c"], s["K_a"])


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of ``R`` (angle < pi) by the textbook formula, not pinocchio's."""
    angle = np.arccos(np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0))
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * (angle / np.sin(angle)) if angle > 1e-12 else w


# ----------------------------------------------------------------------------- torque_overload
def _hand_overload(names, lo, hi, tau):
    """The worst actuated joint by a plain loop: ratio = |tau - mid| / half-range, first one wins ties."""
    best = None
    for k, name in enumerate(names):
        mid, half = 0.5 * (lo[k] + hi[k]), 0.5 * (hi[k] - lo[k])
        r = abs(tau[k] - mid) / half
        if best is None or r > best[2]:
            best = (name, float(tau[k]), r)
    return best


@pytest.mark.parametrize("tau,expected", [
    # l_x far below its lower limit -60 (mid 10, half 70): 85/70; the other joints well inside
    ([-75.0, 0.2, 0.0, 10.0, 0.0, 10.0], ("l_x", -75.0, 85.0 / 70.0)),
    # l_y above its 0.4 N half range (mid 0.2): |0.9 - 0.2| / 0.4 = 1.75
    ([10.0, 0.9, 0.0, 10.0, 0.0, 10.0], ("l_y", 0.9, 1.75)),
    # r_z exactly at its upper limit 70 (mid 10, half 60): ratio 1, the rest below
    ([10.0, 0.2, 20.0, 10.0, 30.0, 70.0], ("r_z", 70.0, 1.0)),
    # r_x on its lower side: |-150 - 10| / 100 = 1.6 beats l_x's |100 - 10| / 70
    ([100.0, 0.2, 0.0, -150.0, 0.0, 10.0], ("r_x", -150.0, 1.6)),
    # a tie of l_z (+50) and r_y (-50), both 0.5 of +/-100: the first actuated joint is reported
    ([10.0, 0.2, 50.0, 10.0, -50.0, 10.0], ("l_z", 50.0, 0.5)),
])
def test_torque_overload_is_the_worst_ratio_of_a_hand_loop(tiny_setup, tau, expected):
    """``torque_overload`` reports ``(joint, tau, |tau - mid| / half)`` of the joint farthest beyond
    its (asymmetric) limits (3.8): hand numbers and an independent loop agree, ties go to the first."""
    _, _, asym = tiny_setup
    names = asym.spec.actuated_joints
    lo = [ASYM_TAU.get(n, (-100.0, 100.0))[0] for n in names]
    hi = [ASYM_TAU.get(n, (-100.0, 100.0))[1] for n in names]
    np.testing.assert_array_equal(asym.tau_min, lo)
    np.testing.assert_array_equal(asym.tau_max, hi)
    joint, t, ratio = torque_overload(asym, np.array(tau))
    assert (joint, t) == expected[:2]
    assert ratio == pytest.approx(expected[2], rel=1e-14)
    hj, ht, hr = _hand_overload(names, lo, hi, tau)
    assert (joint, t) == (hj, ht)
    assert ratio == pytest.approx(hr, rel=1e-14)
    assert isinstance(t, float) and isinstance(ratio, float)


def test_torque_overload_of_symmetric_limits_is_tau_over_tau_max(tiny_setup):
    """Symmetric +/-100 N limits: ``ratio = |tau| / tau_max`` exactly (the docstring's special case)."""
    _, tiny, _ = tiny_setup
    tau = np.array([-10.0, 0.0, G_Z, 130.0, -20.0, G_Z])
    assert torque_overload(tiny, tau) == ("r_x", 130.0, 1.3)
    assert torque_overload(tiny, -tau) == ("r_x", -130.0, 1.3)


# ---------------------------------------------------------------------------- limit_violations
def test_limit_violations_name_value_and_range_of_every_violated_limit(tiny_setup):
    """Every violated position limit (3.7), then every violated torque limit (3.8), in joint order,
    with the value and the range as the user reads them."""
    _, _, asym = tiny_setup
    q = np.zeros(7)
    q[0] = -0.15      # flex_x below -0.1 (URDF)
    q[1] = 0.45       # l_x above its override 0.4
    q[6] = -0.5       # r_z below its override -0.45
    q[2] = 0.5        # l_y exactly at its URDF bound: not violated
    tau = np.array([-75.0, 0.6, 0.0, 120.0, 0.0, 10.0])  # l_x < -60, l_y at 0.6 (not), r_x > 110
    st = State(q, tau, np.zeros(3), np.eye(6))
    assert limit_violations(asym, st) == (
        "q[flex_x] = -0.15 outside [-0.1, 0.1]",
        "q[l_x] = 0.45 outside [-0.3, 0.4]",
        "q[r_z] = -0.5 outside [-0.45, 0.2]",
        "tau_a[l_x] = -75 outside [-60, 80]",
        "tau_a[r_x] = 120 outside [-90, 110]",
    )
    assert limit_violations(asym, State(np.zeros(7), np.zeros(6), np.zeros(3), np.eye(6))) == ()


@pytest.mark.parametrize("kind", ["q", "tau"])
def test_limit_violations_a_hair_inside_and_outside_each_bound(tiny_setup, kind):
    """The bounds are closed with a tolerance ``tol = 1e-9``: a value at the bound or exactly
    ``tol`` beyond it is no violation; ``1e-6`` beyond it is one, on either side alone."""
    _, _, asym = tiny_setup
    if kind == "q":
        names, lower, upper = asym.joint_names, asym.q_lower, asym.q_upper
    else:
        names, lower, upper = asym.spec.actuated_joints, asym.tau_min, asym.tau_max
    tol = 1e-9
    for i, name in enumerate(names):
        lo, hi = lower[i], upper[i]
        for v, violated in ((lo, False), (hi, False), (lo - tol, False), (hi + tol, False),
                            (lo - 1e-6, True), (hi + 1e-6, True)):
            q, tau = np.zeros(7), np.zeros(6)
            (q if kind == "q" else tau)[i] = v
            out = limit_violations(asym, State(q, tau, np.zeros(3), np.eye(6)))
            if violated:
                label = f"q[{name}]" if kind == "q" else f"tau_a[{name}]"
                assert out == (f"{label} = {v:.4g} outside [{lo:.4g}, {hi:.4g}]",), (name, v)
            else:
                assert out == (), (name, v)
        # an explicit tolerance is used as given
        q, tau = np.zeros(7), np.zeros(6)
        (q if kind == "q" else tau)[i] = hi + 1e-3
        st = State(q, tau, np.zeros(3), np.eye(6))
        assert len(limit_violations(asym, st, tol=1e-4)) == 1
        assert limit_violations(asym, st, tol=1e-2) == ()


# ------------------------------------------------------------------------ _problems_before_maps
Z3 = np.zeros(3)


def test_problems_before_maps_texts_and_order():
    """The user-facing texts of the state problems, in their order: the limit texts as given, the
    (E) residual [N m], the tool position error [m], the orientation error [rad], the support
    point's distance to ``X_c`` [m]."""
    limits = ("q[a] = 1 outside [0, 0.5]", "tau_a[b] = 9 outside [-1, 1]")
    out = _problems_before_maps(limits, np.array([0.0, -0.002, 0.001]), np.array([0.0, 3e-4, 4e-4]),
                                np.array([0.0, 0.2, 0.0]), 2.5e-4, 1e-4, 1e-3)
    assert out == [
        "q[a] = 1 outside [0, 0.5]",
        "tau_a[b] = 9 outside [-1, 1]",
        "equilibrium (E) residual 0.002 N m > 0.001",
        "tool position error 0.0005 m > 0.0001",
        "tool orientation error 0.2 rad",
        "support point 0.00025 m off the surface",
    ]
    assert isinstance(out, list)
    assert _problems_before_maps((), np.zeros(4), Z3, None, 0.0, 1e-4, 1e-3) == []


def test_problems_before_maps_thresholds_are_strict():
    """Each problem needs its error strictly above its tolerance: exactly at it is no problem.
    ``pose_tol = 2^-10`` makes the orientation threshold ``1e3 pose_tol = 0.9765625`` exact."""
    tol = 2.0 ** -10
    thr = 1e3 * tol
    assert thr == 0.9765625
    # exactly at every threshold: nothing
    assert _problems_before_maps((), np.array([0.0, -1e-3]), np.array([tol, 0.0, 0.0]),
                                 np.array([0.0, thr, 0.0]), tol, tol, 1e-3) == []
    # just beyond each, alone (0.977 is below 1001 pose_tol = 0.9775390625)
    assert _problems_before_maps((), np.array([0.0, -1.5e-3]), Z3, None, 0.0, tol, 1e-3) == [
        "equilibrium (E) residual 0.0015 N m > 0.001"]
    assert _problems_before_maps((), Z3, np.array([0.0, 0.0, 1.5 * tol]), None, 0.0, tol, 1e-3) == [
        f"tool position error {1.5 * tol:.3g} m > {tol:g}"]
    assert _problems_before_maps((), Z3, Z3, np.array([0.0, 0.0, -0.977]), 0.0, tol, 1e-3) == [
        "tool orientation error 0.977 rad"]
    assert _problems_before_maps((), Z3, Z3, None, 1.5 * tol, tol, 1e-3) == [
        f"support point {1.5 * tol:.3g} m off the surface"]
    # the orientation threshold scales with pose_tol: 0.2 rad is below 1e3 * 1e-3 = 1 rad
    assert _problems_before_maps((), Z3, Z3, np.array([0.2, 0.0, 0.0]), 0.0, 1e-3, 1e-3) == []


# ----------------------------------------------------------------------------------- linearize
@pytest.fixture(scope="module")
def panda_case(dual_panda):
    """A dual-Panda equilibrium state in the Panda ready pose with a support force and a tool force."""
    m = dual_panda
    q = np.concatenate([np.zeros(4), PANDA_READY, PANDA_READY])
    f_c = np.array([-10.0, 5.0, 20.0])
    f_e = np.array([10.0, 0.0, 0.0])
    lo, hi = m.K_a_bounds
    K_a = np.diag(np.sqrt(lo * hi))
    return m, equilibrium_state(m, q, f_c, f_e, K_a), f_c, f_e


def _embed(m, K_a):
    out = np.zeros((m.nv, m.nv))
    for r, i in enumerate(m.act_idx):
        for c, j in enumerate(m.act_idx):
            out[i, j] = K_a[r, c]
    return out


def _K_f_full(m):
    out = np.zeros((m.nv, m.nv))
    for r, i in enumerate(m.flex_idx):
        for c, j in enumerate(m.flex_idx):
            out[i, j] = m.spec.K_f[r, c]
    return out


def test_linearize_K_geo_is_the_finite_difference_of_E(panda_case):
    """``K_geo`` (3.16) is the derivative of ``g + J_c^T f_c + J_e^T f_e`` with the forces fixed in
    the world: central differences of (E)'s left-hand side (minus ``S_f K_f S_f^T``), part by part,
    and the one-pass total of ``parts=False``."""
    m, st, f_c, f_e = panda_case
    q = st.q
    Kf = _K_f_full(m)
    sc, se = m.support_frame, m.task_frame
    fd_total = _fd(lambda x: m.static_torque(x, [(sc, f_c), (se, f_e)]), q) - Kf
    fd_grav = _fd(lambda x: m.static_torque(x, []), q) - Kf
    fd_contact = _fd(lambda x: m.static_torque(x, [(sc, f_c)]), q) - Kf - fd_grav
    fd_task = _fd(lambda x: m.static_torque(x, [(se, f_e)]), q) - Kf - fd_grav
    assert np.abs(fd_contact).max() > 1.0 and np.abs(fd_task).max() > 1.0  # both wrenches matter
    K_geo, maps = linearize(m, q, f_c, f_e, st.K_a, 3, 3)
    np.testing.assert_allclose(K_geo.gravity, fd_grav, atol=1e-6)
    np.testing.assert_allclose(K_geo.contact, fd_contact, atol=1e-6)
    np.testing.assert_allclose(K_geo.task, fd_task, atol=1e-6)
    np.testing.assert_allclose(K_geo.total, fd_total, atol=1e-6)
    K_tot, maps2 = linearize(m, q, f_c, f_e, st.K_a, 3, 3, parts=False)
    assert isinstance(K_tot, np.ndarray) and K_tot.shape == (m.nv, m.nv)
    np.testing.assert_allclose(K_tot, fd_total, atol=1e-6)
    np.testing.assert_allclose(maps2.B_tau, maps.B_tau, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(maps2.B_c, maps.B_c, rtol=1e-9, atol=1e-12)
    # without the support contact its force is ignored: no contact part, no B_c
    K_geo0, maps0 = linearize(m, q, f_c, f_e, st.K_a, 3, None)
    np.testing.assert_array_equal(K_geo0.contact, 0.0)
    np.testing.assert_allclose(K_geo0.total, fd_grav + fd_task, atol=1e-6)
    assert maps0.B_c is None
    K_tot0, _ = linearize(m, q, f_c, f_e, st.K_a, 3, None, parts=False)
    np.testing.assert_allclose(K_tot0, fd_grav + fd_task, atol=1e-6)


def _independent_maps(m, q, K_a, K_geo_total, task_rows, contact_rows, check=True):
    """The maps from ``Kbar`` (3.15) and the Jacobians assembled here: the Jacobians' point rows
    are checked against finite differences of the frame positions."""
    J_e = m.jacobian(q, m.task_frame, 6)[:task_rows]
    np.testing.assert_allclose(J_e[:3], _fd(lambda x: m.placement(x, m.task_frame).translation, q), atol=1e-8)
    J_c = None
    if contact_rows is not None:
        J_c = m.jacobian(q, m.support_frame, 6)[:contact_rows]
        np.testing.assert_allclose(J_c[:3], _fd(lambda x: m.placement(x, m.support_frame).translation, q),
                                   atol=1e-8)
    Kbar = _K_f_full(m) + _embed(m, K_a) + K_geo_total
    tau_lim = np.array([0.5 * (m.tau_max[k] - m.tau_min[k]) for k in range(m.n_a)])
    return compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, tau_lim, J_c, check=check)


def _same_maps(a, b, rtol=1e-9):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if y is None:
            assert x is None, f.name
            continue
        assert x.shape == y.shape, f.name
        np.testing.assert_allclose(x, y, rtol=rtol, atol=rtol * max(1.0, np.abs(y).max()), err_msg=f.name)


@pytest.mark.parametrize("task_rows,contact_rows", [(3, 3), (3, None), (6, 3), (3, 6)])
def test_linearize_maps_from_the_task_and_support_jacobians(panda_case, task_rows, contact_rows):
    """The maps (3.17-3.28) of ``linearize`` are those of ``Kbar = S_f K_f S_f^T + S_a K_a S_a^T +
    K_geo`` with the task Jacobian's ``task_rows`` rows and the support Jacobian's
    ``contact_rows`` rows (none: no support contact), ``D = diag(tau_lim)``."""
    m, st, f_c, f_e = panda_case
    fc = np.concatenate([f_c, [0.5, -0.3, 0.2]])[:contact_rows] if contact_rows else f_c
    fe = np.concatenate([f_e, [0.1, 0.2, -0.4]])[:task_rows]
    K_geo, maps = linearize(m, st.q, fc, fe, st.K_a, task_rows, contact_rows)
    ref = m.geometric_stiffness(st.q, fc if contact_rows else None, fe)
    np.testing.assert_allclose(K_geo.total, ref.total, rtol=0, atol=1e-12)
    _same_maps(maps, _independent_maps(m, st.q, st.K_a, ref.total, task_rows, contact_rows))
    assert maps.Lambda.shape == (task_rows, task_rows)
    assert maps.B_tau.shape == (m.n_a, task_rows)
    if contact_rows:
        assert maps.B_c.shape == (contact_rows, task_rows)


def test_linearize_tests_the_condition_number_unless_told_not_to(tiny_setup):
    """By default ``linearize`` refuses a ``Kbar`` with condition number > 1e13 (here
    ``2000 / 1e-12 = 2e15``); with ``check=False`` it returns the maps of that ``Kbar``
    (``diag(k_f, K_a)`` on the prismatic tiny robot, whose ``K_geo`` is zero)."""
    _, tiny, _ = tiny_setup
    q = np.zeros(7)
    K_a = np.diag(ILL_K_A)
    with pytest.raises(NumericalError, match=r"^Kbar is singular \(condition number 2e\+15\)$"):
        linearize(tiny, q, np.array([-10.0, 0.0, 0.0]), np.array([10.0, 0.0, 0.0]), K_a, 3, 3)
    with pytest.raises(NumericalError, match="condition number"):
        linearize(tiny, q, None, np.array([10.0, 0.0, 0.0]), K_a, 3, None, check=True)
    K_geo, maps = linearize(tiny, q, np.array([-10.0, 0.0, 0.0]), np.array([10.0, 0.0, 0.0]), K_a, 3, 3,
                            check=False)
    np.testing.assert_allclose(K_geo.total, 0.0, atol=1e-12)
    np.testing.assert_allclose(maps.Kbar, np.diag(np.concatenate([[K_F_TINY], ILL_K_A])), rtol=0, atol=1e-12)
    # however soft, r_z still carries the task force along z: B_tau[r_z, z] = 1 (tests/test_tiny_hand.py)
    assert maps.B_tau[5, 2] == pytest.approx(1.0, abs=1e-6)


# ------------------------------------------------------------------------------- analyze_state
def _expected_problems(pos_err, rot_err, contact_error, residual, pose_tol=1e-4, limits=()):
    """The state problems written out from the numbers of the test."""
    out = list(limits)
    r = np.abs(residual).max()
    if r > RESIDUAL_TOL:
        out.append(f"equilibrium (E) residual {r:.3g} N m > {RESIDUAL_TOL:g}")
    e = np.sqrt(np.sum(np.square(pos_err)))
    if e > pose_tol:
        out.append(f"tool position error {e:.3g} m > {pose_tol:g}")
    if rot_err is not None and np.sqrt(np.sum(np.square(rot_err))) > 1e3 * pose_tol:
        out.append(f"tool orientation error {np.sqrt(np.sum(np.square(rot_err))):.3g} rad")
    if contact_error > pose_tol:
        out.append(f"support point {contact_error:.3g} m off the surface")
    return tuple(out)


@pytest.fixture(scope="module")
def panda_task(tiny_setup):
    """The tiny task (3-D force box about [10, 0, 0] N, bilateral support on the plane x = -0.2 m)
    with a prescribed tool orientation, read on the dual Panda."""
    task, _, _ = tiny_setup
    return dataclasses.replace(task, orientation=_rot_z(0.3) @ _rot_x(2.9))


@pytest.mark.parametrize("with_contact", [True, False])
def test_analyze_state_every_field_by_independent_computation(panda_case, panda_task, with_contact):
    """Every field of ``analyze_state`` on a hand-placed dual-Panda state (the equilibrium of
    ``panda_case`` with its torques changed by ``delta``): the (E) residual ``-S_a delta``, the pose
    errors, the support point and its plane distance, ``K_geo`` by finite differences, the maps,
    the vertex response and check, the verdict with its problem texts, ``ill_conditioned == ""``."""
    m, st0, f_c, f_e = panda_case
    task = panda_task
    np.testing.assert_array_equal(task.wrench_set.nominal, f_e)
    delta = np.linspace(-0.2, 0.3, m.n_a)
    st = dataclasses.replace(st0, tau_a=st0.tau_a + delta)
    a = analyze_state(m, task, st, with_contact=with_contact)
    q = st.q
    # (E): g + S_f K_f q_f + J_c^T f_c + J_e^T f_e - S_a tau_a
    J_c3 = _fd(lambda x: m.placement(x, m.support_frame).translation, q)
    J_e3 = _fd(lambda x: m.placement(x, m.task_frame).translation, q)
    lhs = m.gravity(q) + _K_f_full(m) @ q + J_c3.T @ f_c + J_e3.T @ f_e
    res = lhs.copy()
    res[m.act_idx] -= st.tau_a
    np.testing.assert_allclose(a.equilibrium_residual, res, atol=1e-7)
    np.testing.assert_allclose(a.equilibrium_residual[m.act_idx], -delta, atol=1e-7)
    np.testing.assert_allclose(a.equilibrium_residual[m.flex_idx], 0.0, atol=1e-9)
    # the pose of the tool and the support point
    oMe = m.placement(q, m.task_frame)
    np.testing.assert_allclose(a.task_position_error, oMe.translation - task.position, atol=1e-14)
    rot = _log3(task.orientation.T @ oMe.rotation)
    assert np.linalg.norm(rot) > 0.1
    np.testing.assert_allclose(a.task_orientation_error, rot, atol=1e-9)
    p_c = m.placement(q, m.support_frame).translation
    np.testing.assert_allclose(a.contact_point, p_c, atol=1e-14)
    n, p0 = task.surface.normal, task.surface.point
    assert a.contact_error == pytest.approx(abs(float(n @ (p_c - p0))), abs=1e-12)
    assert a.contact_error > 0.1
    assert a.limit_violations == ()
    # K_geo by finite differences, with or without the support force
    sc, se = m.support_frame, m.task_frame
    wr = [(sc, f_c), (se, f_e)] if with_contact else [(se, f_e)]
    fd = _fd(lambda x: m.static_torque(x, wr), q) - _K_f_full(m)
    np.testing.assert_allclose(a.K_geo.total, fd, atol=1e-6)
    if with_contact:
        assert np.abs(a.K_geo.contact).max() > 1.0
    else:
        np.testing.assert_array_equal(a.K_geo.contact, 0.0)
    assert np.abs(a.K_geo.task).max() > 1.0
    # the maps
    ref = m.geometric_stiffness(q, f_c if with_contact else None, f_e).total
    _same_maps(a.maps, _independent_maps(m, q, st.K_a, ref, 3, 3 if with_contact else None))
    assert a.with_contact is with_contact
    # the affine vertex response and the check of the task's vertices (3.20, 3.23, 3.22, 3.25)
    r = a.response
    np.testing.assert_array_equal(r.f_e0, f_e)
    np.testing.assert_array_equal(r.tau_a0, st.tau_a)
    np.testing.assert_array_equal(r.B_tau, a.maps.B_tau)
    if with_contact:
        np.testing.assert_array_equal(r.f_c0, st.f_c)
        np.testing.assert_array_equal(r.B_c, a.maps.B_c)
    else:
        assert r.f_c0 is None and r.B_c is None
    V = task.wrench_set.vertices
    for k, v in enumerate(V):
        tau = st.tau_a + a.maps.B_tau @ (v - f_e)
        np.testing.assert_allclose(a.check.tau_a[k], tau, atol=1e-9)
        torque_slacks = []
        for j in range(m.n_a):
            torque_slacks += [m.tau_max[j] - tau[j], tau[j] - m.tau_min[j]]
        np.testing.assert_allclose(a.check.slacks[k, :2 * m.n_a], torque_slacks, atol=1e-9)
        if with_contact:
            fcv = st.f_c + a.maps.B_c @ (v - f_e)
            np.testing.assert_allclose(a.check.f_c[k], fcv, atol=1e-9)
            alpha = task.contact.alpha
            cs = []
            for j in range(3):
                cs += [alpha - fcv[j], alpha + fcv[j]]
            np.testing.assert_allclose(a.check.slacks[k, 2 * m.n_a:], cs, atol=1e-9)
    assert a.check.slacks.shape == (len(V), 2 * m.n_a + (6 if with_contact else 0))
    ref_check = check_response(V, VertexResponse(f_e, st.tau_a, a.maps.B_tau, st.f_c if with_contact else None,
                                                 a.maps.B_c if with_contact else None),
                               TorqueBox.of(m), Margins(), task.contact if with_contact else None)
    np.testing.assert_allclose(a.check.slacks, ref_check.slacks, atol=1e-9)
    # the problems and the verdict: the residual (max |delta| = 0.3 N m), the pose and the support
    # point (its distance only with the contact)
    expected = _expected_problems(a.task_position_error, rot, a.contact_error if with_contact else 0.0,
                                  res, task.solver.pose_tol)
    assert len(expected) == (4 if with_contact else 3)
    assert expected[0] == "equilibrium (E) residual 0.3 N m > 0.001"
    assert a.state_problems(task.solver.pose_tol) == expected
    assert a.verdict.state_problems == expected
    assert a.verdict.wrench_set_fits == bool(a.check.slacks.min() >= 0)
    assert a.verdict.min_slack == pytest.approx(a.check.slacks.min(), abs=1e-12)
    assert a.ill_conditioned == "" and isinstance(a.ill_conditioned, str)


def test_analyze_state_without_orientation_has_none(tiny_setup):
    """A position-only task: no orientation error at all (``None``), and a clean tiny state is no
    problem: no texts, ``ill_conditioned == ""``."""
    task, tiny, _ = tiny_setup
    assert task.orientation is None
    a = analyze_state(tiny, task, _tiny_state())
    assert a.task_orientation_error is None
    assert a.state_problems() == ()
    assert a.verdict.state_problems == ()
    assert a.ill_conditioned == ""


def test_analyze_state_orientation_error_on_tiny(tiny_setup):
    """tiny's tool never turns (all joints prismatic, ``R = I``): with ``R_d = Rz(0.5)`` the error
    is ``log3(R_d^T) = [0, 0, -0.5]`` [rad], a state problem ("tool orientation error 0.5 rad")."""
    task, tiny, _ = tiny_setup
    t = dataclasses.replace(task, orientation=_rot_z(0.5))
    a = analyze_state(tiny, t, _tiny_state())
    np.testing.assert_allclose(a.task_orientation_error, [0.0, 0.0, -0.5], atol=1e-14)
    assert a.state_problems() == ("tool orientation error 0.5 rad",)
    # an error below 1e3 pose_tol = 0.1 rad is tolerated
    small = analyze_state(tiny, dataclasses.replace(task, orientation=_rot_z(0.05)), _tiny_state())
    np.testing.assert_allclose(small.task_orientation_error, [0.0, 0.0, -0.05], atol=1e-14)
    assert small.state_problems() == ()


def _ill_text(why: str) -> str:
    cond = K_F_TINY / ILL_K_A[-1]  # Kbar = diag(k_f, K_a): largest over smallest
    return (f"stiffness analysis ill-conditioned (Kbar is singular (condition number {cond:.3g})); "
            f"the state is rejected anyway: {why}")


def test_ill_conditioned_state_rejected_for_its_torque(tiny_setup):
    """Ill-conditioned maps at a state whose nominal torque is 1.5 times its limit (r_x = 150 N of
    +/-100 N): the maps are taken without the condition test and the reason names the torque."""
    task, tiny, _ = tiny_setup
    tau = np.array([-10.0, 0.0, G_Z, 150.0, 0.0, G_Z])
    st = _tiny_state(tau_a=tau, K_a=np.diag(ILL_K_A))
    a = analyze_state(tiny, task, st)
    ill = _ill_text("its nominal torque at r_x is 150, 1.5 times its limit")
    assert ill.startswith("stiffness analysis ill-conditioned (Kbar is singular (condition number 2e+15))")
    assert a.ill_conditioned == ill
    problems = ("tau_a[r_x] = 150 outside [-100, 100]", "equilibrium (E) residual 140 N m > 0.001", ill)
    assert a.state_problems() == problems
    assert a.verdict.state_problems == problems
    np.testing.assert_allclose(a.maps.Kbar, np.diag(np.concatenate([[K_F_TINY], ILL_K_A])), atol=1e-12)
    np.testing.assert_allclose(a.equilibrium_residual, [0, 0, 0, 0, -140.0, 0, 0], atol=1e-12)


@pytest.mark.parametrize("r_x,joint_text", [
    (100.0, None),            # exactly at the limit: ratio 1, not beyond it
    (190.0, "its nominal torque at r_x is 190, 1.9 times its limit"),   # 1 < ratio < 2
    (250.0, "its nominal torque at r_x is 250, 2.5 times its limit"),
])
def test_ill_conditioned_reason_is_the_torque_only_beyond_the_limit(tiny_setup, r_x, joint_text):
    """The reason names the torque when its ratio is > 1; at ratio exactly 1 it is the first state
    problem (here the only one, the (E) residual ``r_x - 10`` N)."""
    task, tiny, _ = tiny_setup
    st = _tiny_state(tau_a=[-10.0, 0.0, G_Z, r_x, 0.0, G_Z], K_a=np.diag(ILL_K_A))
    a = analyze_state(tiny, task, st)
    residual = f"equilibrium (E) residual {r_x - 10.0:.3g} N m > 0.001"
    if joint_text is None:
        assert a.state_problems()[0] == residual
        assert a.ill_conditioned == _ill_text(residual)
    else:
        assert a.ill_conditioned == _ill_text(joint_text)
    assert a.state_problems()[-1] == a.ill_conditioned


def test_ill_conditioned_state_rejected_for_its_orientation_alone(tiny_setup):
    """Ill-conditioned maps at a state whose only problem is the tool orientation (Rz(0.5) asked,
    identity reached): not raised; the reason is the orientation error."""
    task, tiny, _ = tiny_setup
    t = dataclasses.replace(task, orientation=_rot_z(0.5))
    a = analyze_state(tiny, t, _tiny_state(K_a=np.diag(ILL_K_A)))
    assert a.ill_conditioned == _ill_text("tool orientation error 0.5 rad")
    assert a.state_problems() == ("tool orientation error 0.5 rad", a.ill_conditioned)
    np.testing.assert_allclose(a.task_orientation_error, [0.0, 0.0, -0.5], atol=1e-14)


@pytest.mark.parametrize("with_contact", [True, False])
def test_ill_conditioned_state_without_problems_is_raised(tiny_setup, with_contact):
    """Ill-conditioned maps at a state with no problem of its own (the clean tiny state; without the
    support contact its distance to the surface does not count) are a real failure: raised."""
    task, tiny, _ = tiny_setup
    st = _tiny_state(K_a=np.diag(ILL_K_A))
    with pytest.raises(NumericalError, match=r"^Kbar is singular \(condition number 2e\+15\)$"):
        analyze_state(tiny, task, st, with_contact=with_contact)


def test_ill_conditioned_state_with_the_support_off_its_surface_alone(tiny_setup):
    """The support point 0.05 m off the plane is the only problem with the contact (reason: that
    distance); without the contact it does not count and the ill-conditioning is raised."""
    task, tiny, _ = tiny_setup
    q = np.zeros(7)
    q[1] = 0.05  # l_x: the support point moves off the plane x = -0.2, the tool stays
    st = _tiny_state(q=q, K_a=np.diag(ILL_K_A))
    a = analyze_state(tiny, task, st)
    assert a.contact_error == pytest.approx(0.05, abs=1e-15)
    why = "support point 0.05 m off the surface"
    assert a.ill_conditioned == _ill_text(why)
    assert a.state_problems() == (why, a.ill_conditioned)
    with pytest.raises(NumericalError):
        analyze_state(tiny, task, st, with_contact=False)


def test_ill_conditioned_maps_of_a_revolute_robot(panda_case, panda_task):
    """The ill-conditioned path on the dual Panda (one ``K_a`` entry 1e17: condition number > 1e13):
    ``K_geo`` still holds both wrenches (finite differences), the maps are those of the task's rows
    and the 3-row support without the condition test, and the reason is the first state problem."""
    m, st0, f_c, f_e = panda_case
    K_a = st0.K_a.copy()
    K_a[3, 3] = 1e17
    st = dataclasses.replace(st0, K_a=K_a)
    task = dataclasses.replace(panda_task, orientation=None)
    a = analyze_state(m, task, st)
    fd_c = _fd(lambda x: m.static_torque(x, [(m.support_frame, f_c)]) - m.static_torque(x, []), st.q)
    fd_e = _fd(lambda x: m.static_torque(x, [(m.task_frame, f_e)]) - m.static_torque(x, []), st.q)
    np.testing.assert_allclose(a.K_geo.contact, fd_c, atol=1e-6)
    np.testing.assert_allclose(a.K_geo.task, fd_e, atol=1e-6)
    assert np.abs(fd_c).max() > 1.0 and np.abs(fd_e).max() > 1.0
    ref = m.geometric_stiffness(st.q, f_c, f_e).total
    ind = _independent_maps(m, st.q, K_a, ref, 3, 3, check=False)
    np.testing.assert_allclose(a.maps.Kbar, ind.Kbar, rtol=0, atol=1e-9)
    assert a.maps.Lambda.shape == (3, 3) and a.maps.B_c.shape == (3, 3)
    np.testing.assert_allclose(a.maps.B_tau, ind.B_tau, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(a.maps.B_c, ind.B_c, rtol=1e-6, atol=1e-6)
    first = a.state_problems(task.solver.pose_tol)[0]
    assert first.startswith("tool position error ")
    cond = np.linalg.cond(ind.Kbar)
    assert cond > 1e13
    assert a.ill_conditioned.startswith("stiffness analysis ill-conditioned (Kbar is singular (condition number ")
    assert a.ill_conditioned.endswith(f"); the state is rejected anyway: {first}")
