"""The configuration problem (thesis 3.33, docs/method.md "Configuration problem") number by
number (issue 27): the cost, the equality rows (3.33b) and their Jacobian, the inequality rows,
the bounds and the start force, each compared with an independent evaluation written here with
plain loops (the rotation error from the axis-angle formula, the least-squares balance from
the normal equations, the clearance rows from a stand-in collision model) at random,
non-special configurations of the dual Panda where every term counts: a prescribed tool
orientation, a 6-row bar grip, active margins and torque limits of two sizes (87 and 12 N m).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.io.task_file import read_task
from wrenchplan.model import RobotModel
from wrenchplan.solve.config_problem import ConfigProblem, Evaluation, initial_contact_force

from conftest import ROBOTS, ROOT, TINY_TASK, random_q
from finite_differences import central_jacobian as _fd

TASKS = ROOT / "tasks"


def _task(name, **solver):
    task = read_task(TASKS / f"{name}.yaml")
    return replace(task, solver=replace(task.solver, **solver)) if solver else task


def _log3(R):
    """Rotation vector of ``R`` by the axis-angle formula (for 0 < angle < pi)."""
    angle = np.arccos(np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0))
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2.0 * np.sin(angle))
    return angle * axis


def _point(model, q, frame):
    return np.array(model.placement(q, frame).translation)


def _random_z(prob, model, seed, scale=20.0):
    rng = np.random.default_rng(seed)
    q = random_q(model, rng, 0.6)
    return prob.pack(q, rng.normal(0.0, scale, prob.n_c))


class _Clearance:
    """A stand-in for :class:`~wrenchplan.collision.CollisionModel`: two clearance rows
    (``>= 0`` when clear) that depend on ``q`` and on the clearance margin."""

    def __init__(self, ran=True):
        self.ran = ran

    def clearance_rows(self, q, clearance):
        return np.array([0.3 + q[0] - clearance, 0.5 * q[1] - q[2] - 2.0 * clearance])


# ------------------------------------------------------------------ equalities (3.33b)
def test_equalities_are_the_pose_support_and_flexible_rows_by_hand(dual_panda):
    """(3.33b) with a prescribed tool orientation and a bar grip: rows ``1e3 (x_e - x_e^d)``
    [mm], ``1e3 log3(R_d^T R_e)`` [mrad], ``1e3`` times the two distances of the contact point
    from the bar's axis (their norm is basis-free) and the flexible rows of (E) [N m]."""
    task = _task("extra/impossible_wrist")
    prob = ConfigProblem(dual_panda, task)
    m = dual_panda
    assert prob.n_eq == 3 + 3 + 2 + m.n_f
    for seed in (1, 2):
        z = _random_z(prob, m, seed)
        q, f_c = z[: m.nv], z[m.nv:] * task.contact.force_scale
        eq = prob.equalities(z)
        oMe = m.placement(q, m.task_frame)
        np.testing.assert_allclose(eq[:3], 1e3 * (np.array(oMe.translation) - task.position), rtol=1e-12, atol=1e-9)
        rot = _log3(task.orientation.T @ np.array(oMe.rotation))
        assert 0.1 < np.linalg.norm(rot) < 3.0  # a non-special angle
        np.testing.assert_allclose(eq[3:6], 1e3 * rot, rtol=1e-9, atol=1e-9)
        p = _point(m, q, m.support_frame)
        a, b = task.surface.point, task.surface.end
        d = (b - a) / np.linalg.norm(b - a)
        r = p - a
        dist = np.linalg.norm(r - (r @ d) * d)
        assert dist > 0.01
        assert np.linalg.norm(eq[6:8]) == pytest.approx(1e3 * dist, rel=1e-12)
        tau = m.static_torque(q, [(m.support_frame, f_c), (m.task_frame, task.wrench_set.nominal)])
        np.testing.assert_allclose(eq[8:], tau[m.flex_idx], rtol=1e-12, atol=1e-9)
        assert np.abs(eq[8:]).min() > 1e-3
        assert prob.equality_residual(z).tobytes() == eq.tobytes()


def test_equality_jacobian_with_a_prescribed_orientation_matches_central_differences(dual_panda):
    """The analytic Jacobian of (3.33b) (pose rows through ``Jlog3``, the bar's rows, the
    flexible rows with ``K_geo + K_f`` and ``J_c^T s``) against central differences of the
    equality rows, on the 6-D orientation task where every block of rows is present."""
    task = _task("extra/impossible_wrist")
    prob = ConfigProblem(dual_panda, task)
    for seed in (3, 4):
        z = _random_z(prob, dual_panda, seed)
        J = prob.equality_jacobian(z)
        J_fd = _fd(prob.equalities, z)
        assert J.shape == (prob.n_eq, len(z))
        scale = np.abs(J_fd).max(axis=1, keepdims=True)
        assert scale.min() > 1e-3  # every row depends on z
        np.testing.assert_allclose(J / scale, J_fd / scale, atol=2e-6)


def test_residual_scale_divides_the_flexible_rows_and_their_jacobian(dual_panda):
    """``residual_scale`` (the docstring: (E) residuals in [N m]/``residual_scale``) divides
    the flexible rows of the equalities and the same rows of their Jacobian, nothing else."""
    task = _task("extra/pipe_grasp_6d")
    base, scaled = ConfigProblem(dual_panda, task), ConfigProblem(dual_panda, task)
    scaled.residual_scale = 4.0
    z = _random_z(base, dual_panda, 5)
    nf = dual_panda.n_f
    e0, e1 = base.equalities(z), scaled.equalities(z)
    np.testing.assert_array_equal(e1[:-nf], e0[:-nf])
    np.testing.assert_allclose(e1[-nf:], e0[-nf:] / 4.0, rtol=1e-15)
    assert np.abs(e0[-nf:]).min() > 1e-3
    J0, J1 = base.equality_jacobian(z), scaled.equality_jacobian(z)
    np.testing.assert_array_equal(J1[:-nf], J0[:-nf])
    np.testing.assert_allclose(J1[-nf:], J0[-nf:] / 4.0, rtol=1e-15)
    J_fd = _fd(scaled.equalities, z)
    scale = np.abs(J_fd).max(axis=1, keepdims=True)
    np.testing.assert_allclose(J1 / scale, J_fd / scale, atol=2e-6)


# ------------------------------------------------------------------ cost (3.33a)
def _hand_cost(model, task, z, w_tau, w_fc, w_geo):
    """``w_tau sum (tau_a,i / tau_lim,i)^2 + w_fc sum (f_c,j / s)^2 + w_geo sum K_ij^2`` with
    ``K = K_geo`` at ``(q, f_c = 0, f_e*)`` from the three-pass ``geometric_stiffness``."""
    s = task.contact.force_scale
    q, f_c = z[: model.nv], z[model.nv:] * s
    tau = model.static_torque(q, [(model.support_frame, f_c), (model.task_frame, task.wrench_set.nominal)])
    t_sum = 0.0
    for k, i in enumerate(model.act_idx):
        t_sum += (tau[i] / model.tau_lim[k]) ** 2
    f_sum = 0.0
    for f in f_c:
        f_sum += (f / s) ** 2
    K = model.geometric_stiffness(q, None, task.wrench_set.nominal).total
    k_sum = 0.0
    for row in K:
        for v in row:
            k_sum += v * v
    return w_tau * t_sum + w_fc * f_sum + w_geo * k_sum, (t_sum, f_sum, k_sum)


@pytest.mark.parametrize("weights", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.7, 1.3, 0.4),
                                     (1.0, 1.0, 1e-6)])
def test_cost_is_the_weighted_sum_of_its_three_terms(dual_panda, weights):
    """The cost of (3.33) is ``w_tau |D^-1 tau_a|^2 + w_fc |f_c/s|^2 + w_geo ||K_geo||_F^2``
    (docs/method.md; the thesis's sum of squared singular values), term by term and with
    weights below one (the default ``w_geo = 1e-6``); the task wrench ``f_e* != 0`` enters
    ``K_geo``."""
    w_tau, w_fc, w_geo = weights
    task = _task("extra/pipe_grasp_6d", w_tau=w_tau, w_fc=w_fc, w_geo=w_geo)
    prob = ConfigProblem(dual_panda, task)
    z = _random_z(prob, dual_panda, 6)
    expected, (t_sum, f_sum, k_sum) = _hand_cost(dual_panda, task, z, w_tau, w_fc, w_geo)
    assert min(t_sum, f_sum) > 0.1 and k_sum > 1e5
    K_no_fe = dual_panda.geometric_stiffness(z[: dual_panda.nv], None, None).total
    assert abs(np.sum(K_no_fe ** 2) - k_sum) > 1e-6 * k_sum  # f_e* matters
    assert prob.cost(z) == pytest.approx(expected, rel=1e-10)


def test_the_cost_without_a_geometric_weight_has_no_stiffness_term(dual_panda):
    """``w_geo = 0``: the cost is the torque and force terms alone."""
    task = _task("bilateral_II", w_tau=0.5, w_fc=2.0, w_geo=0.0)
    prob = ConfigProblem(dual_panda, task)
    z = _random_z(prob, dual_panda, 7)
    expected, _ = _hand_cost(dual_panda, task, z, 0.5, 2.0, 0.0)
    assert prob.cost(z) == pytest.approx(expected, rel=1e-12)


# ------------------------------------------------------------------ inequalities
def _hand_inequalities(model, task, z, collision=None):
    """Torque rows ``(tau - (tau_max - m_t))/tau_lim``, ``((tau_min + m_t) - tau)/tau_lim``; the
    bilateral box ``(+-f_j - (alpha - m_c))/alpha``; the plane's rectangle [m]; minus the
    clearance rows."""
    s = task.contact.force_scale
    q, f_c = z[: model.nv], z[model.nv:] * s
    mt, mc = task.margins.torque, task.margins.contact
    tau = model.static_torque(q, [(model.support_frame, f_c), (model.task_frame, task.wrench_set.nominal)])
    upper, lower = [], []
    for k, i in enumerate(model.act_idx):
        upper.append((tau[i] - (model.tau_max[k] - mt)) / model.tau_lim[k])
        lower.append(((model.tau_min[k] + mt) - tau[i]) / model.tau_lim[k])
    alpha = task.contact.alpha
    contact = [(f - (alpha - mc)) / alpha for f in f_c] + [(-f - (alpha - mc)) / alpha for f in f_c]
    S = task.surface
    r = _point(model, q, model.support_frame) - S.point
    ru, rv = r @ S.u_axis, r @ S.v_axis
    surface = [S.u_bounds[0] - ru, ru - S.u_bounds[1], S.v_bounds[0] - rv, rv - S.v_bounds[1]]
    rows = upper + lower + contact + surface
    if collision is not None:
        c = task.margins.clearance
        rows += [-(0.3 + q[0] - c), -(0.5 * q[1] - q[2] - 2.0 * c)]
    return np.array(rows)


def test_inequalities_row_by_row_with_active_margins_and_a_collision_model(dual_panda):
    """The inequality rows of (3.33) ``<= 0`` in their order (torques up, torques down,
    ``f_c in W_c`` with the contact margin, the surface bounds, minus the clearance rows with
    ``margins.clearance``) against a hand loop, at a point where a contact row is active
    (``f_c,x`` just inside ``alpha - margin``) and the torque limits have two sizes."""
    task = _task("bilateral_II")
    task = replace(task, margins=replace(task.margins, clearance=0.037))
    assert task.margins.torque == 0.5 and task.margins.contact == 2.0
    cm = _Clearance()
    prob = ConfigProblem(dual_panda, task, collision=cm)
    assert prob.collision is cm
    m = dual_panda
    q = random_q(m, np.random.default_rng(8), 0.6)
    z = prob.pack(q, np.array([67.5, -31.0, 12.0]))
    g = prob.inequalities(z)
    expected = _hand_inequalities(m, task, z, cm)
    assert prob.n_ineq == len(g) == 2 * m.n_a + 2 * 3 + 4 + 2 == len(expected)
    np.testing.assert_allclose(g, expected, rtol=1e-12, atol=1e-12)
    assert g[2 * m.n_a] == pytest.approx(-0.5 / 70.0, rel=1e-12)  # the active contact row
    assert len(set(np.round(np.abs(g), 9))) == len(g)  # no two rows equal up to sign
    np.testing.assert_allclose(prob.contact_set_inequalities(prob.unpack(z)[1]), expected[2 * m.n_a: 2 * m.n_a + 6],
                               rtol=1e-12)


def test_a_collision_model_that_did_not_run_adds_no_rows(dual_panda):
    """A collision model without geometry (``ran`` false) is dropped: no clearance rows."""
    task = _task("bilateral_II")
    prob = ConfigProblem(dual_panda, task, collision=_Clearance(ran=False))
    assert prob.collision is None
    z = _random_z(prob, dual_panda, 9)
    g = prob.inequalities(z)
    assert prob.n_ineq == len(g) == 2 * dual_panda.n_a + 6 + 4
    np.testing.assert_allclose(g, _hand_inequalities(dual_panda, task, z), rtol=1e-12, atol=1e-12)


def test_friction_inequality_has_the_contact_margin(dual_panda):
    """A frictional support: one row ``(|f_t| - mu f_n + m_c)/s`` with the contact margin."""
    task = _task("friction_I")
    prob = ConfigProblem(dual_panda, task)
    n = task.contact.normal
    f = 30.0 * n + np.array([0.0, 4.0, -7.0])
    fn = f @ n
    ft = np.linalg.norm(f - fn * n)
    expected = (ft - task.contact.mu * fn + task.margins.contact) / task.contact.force_scale
    np.testing.assert_allclose(prob.contact_set_inequalities(f), [expected], rtol=1e-12)


# ------------------------------------------------------------------ evaluation, bounds
def test_evaluate_returns_the_standalone_quantities_and_caches_the_last_point(dual_panda):
    """:meth:`evaluate` gives ``q``, ``f_c = s z_f``, the actuated and flexible rows of (E),
    the pose error and the contact point, each equal to its standalone computation; the same
    point (as a copy, as a list of ints) returns the cached object, another point a new one."""
    task = _task("extra/impossible_wrist")
    prob = ConfigProblem(dual_panda, task)
    m, s = dual_panda, task.contact.force_scale
    z = _random_z(prob, m, 10)
    ev = prob.evaluate(z)
    assert isinstance(ev, Evaluation)
    q, f_c = z[: m.nv], z[m.nv:] * s
    np.testing.assert_array_equal(ev.q, q)
    np.testing.assert_allclose(ev.f_c, f_c, rtol=1e-15)
    tau = m.static_torque(q, [(m.support_frame, f_c), (m.task_frame, task.wrench_set.nominal)])
    np.testing.assert_allclose(ev.tau_a, tau[m.act_idx], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ev.flex_residual, tau[m.flex_idx], rtol=1e-12, atol=1e-12)
    oMe = m.placement(q, m.task_frame)
    np.testing.assert_allclose(ev.pose_error[:3], np.array(oMe.translation) - task.position, atol=1e-14)
    np.testing.assert_allclose(ev.pose_error[3:], _log3(task.orientation.T @ np.array(oMe.rotation)), atol=1e-11)
    np.testing.assert_allclose(ev.contact_point, _point(m, q, m.support_frame), atol=1e-14)
    assert prob.evaluate(z.copy()) is ev
    other = prob.evaluate(z + 0.01)
    assert other is not ev and not np.array_equal(other.q, ev.q)
    assert prob.evaluate(z + 0.01) is other
    # integer input: evaluated as the float vector, and the same cache entry as the floats
    zi = np.round(z).astype(int)
    ev_i = prob.evaluate(list(zi))
    assert ev_i.q.dtype == float and ev_i.f_c.dtype == float
    assert prob.evaluate(zi.astype(float)) is ev_i
    ev_f = ConfigProblem(dual_panda, task).evaluate(zi.astype(float))
    np.testing.assert_array_equal(ev_i.tau_a, ev_f.tau_a)
    np.testing.assert_array_equal(ev_i.pose_error, ev_f.pose_error)


def test_bounds_are_the_joint_limits_and_ten_force_scales(dual_panda):
    """Bounds of ``z = [q; f_c/s]``: the model's joint limits, then ``+-10`` per scaled force row."""
    for name, rows in (("bilateral_II", 3), ("extra/pipe_grasp_6d", 6)):
        prob = ConfigProblem(dual_panda, _task(name))
        lo, hi = prob.bounds()
        np.testing.assert_array_equal(lo, np.concatenate([dual_panda.q_lower, np.full(rows, -10.0)]))
        np.testing.assert_array_equal(hi, np.concatenate([dual_panda.q_upper, np.full(rows, 10.0)]))


# ------------------------------------------------------------------ start force
@pytest.mark.parametrize("name", ["bilateral_II", "extra/pipe_grasp_6d"])
def test_initial_contact_force_is_the_least_squares_balance_of_the_flexible_rows(dual_panda, name):
    """``f_c = argmin |tau0_f + A f|``, ``A = (J_c^T)_f``, ``tau0`` the left-hand side of (E)
    without the contact: the normal equations when ``A`` has full column rank (3 rows, 4
    flexible joints), the minimum-norm solution ``-A^T (A A^T)^-1 tau0_f`` when it has more
    columns (a 6-row grip); a bilateral contact adds no preload."""
    task = _task(name)
    prob = ConfigProblem(dual_panda, task)
    m = dual_panda
    q = random_q(m, np.random.default_rng(11), 0.6)
    tau0 = m.static_torque(q, [(m.task_frame, task.wrench_set.nominal)])[m.flex_idx]
    A = m.jacobian(q, m.support_frame, prob.n_c).T[m.flex_idx]
    if A.shape[1] <= A.shape[0]:
        expected = -np.linalg.solve(A.T @ A, A.T @ tau0)
    else:
        expected = -A.T @ np.linalg.solve(A @ A.T, tau0)
    f_c = initial_contact_force(prob, q)
    assert np.abs(expected).max() > 1.0
    np.testing.assert_allclose(f_c, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())
    balanced = m.static_torque(q, [(m.support_frame, f_c), (m.task_frame, task.wrench_set.nominal)])[m.flex_idx]
    np.testing.assert_allclose(A.T @ balanced, 0.0, atol=1e-8 * np.abs(tau0).max())  # the residual is orthogonal


def test_initial_contact_force_of_a_rigid_robot_is_zero():
    """No flexible joints: nothing to balance, ``f_c = 0`` (``n_c`` rows)."""
    spec = read_robot_spec(ROBOTS / "tiny.yaml")
    spec = replace(spec, flexible_joints=(), actuated_joints=spec.actuated_joints + spec.flexible_joints,
                   K_f=np.zeros((0, 0)), B_f=np.zeros((0, 0)),
                   torque_limits={**spec.torque_limits, "flex_x": (-100.0, 100.0)})  # no URDF effort
    rigid = RobotModel(spec)
    assert rigid.n_f == 0
    task = read_task(TINY_TASK)
    prob = ConfigProblem(rigid, task)
    f_c = initial_contact_force(prob, rigid.neutral())
    np.testing.assert_array_equal(f_c, np.zeros(3))
