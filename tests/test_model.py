"""RobotModel (wrenchplan/model.py) on the dual-Panda model against finite differences and
against pinocchio's RNEA with external forces (an independent algorithm)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from conftest import random_q

H = 1e-6
SEEDS = (11, 12, 13)


def _wrench(rng, rows):
    """A random wrench of ~20 N and ~5 N m (3 rows: force only)."""
    w = np.concatenate([rng.normal(size=3) * 20.0 / np.sqrt(3), rng.normal(size=3) * 5.0 / np.sqrt(3)])
    return w[:rows]


def _fd(fun, q, h=H):
    """Central finite-difference Jacobian of ``fun`` at ``q`` (columns = d/dq_k)."""
    cols = []
    for k in range(len(q)):
        e = np.zeros(len(q))
        e[k] = h
        cols.append((fun(q + e) - fun(q - e)) / (2 * h))
    return np.array(cols).T


def _assert_close_rel(A, B, rel, what):
    scale = max(np.abs(B).max(), 1.0)
    err = np.abs(A - B).max()
    assert err <= rel * scale, f"{what}: max error {err:.3g} > {rel:g} x {scale:.3g}"


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("rows", (3, 6))
def test_geometric_stiffness_matches_finite_differences(dual_panda, seed, rows):
    m = dual_panda
    rng = np.random.default_rng(seed)
    q = random_q(m, rng)
    f_c, f_e = _wrench(rng, rows), _wrench(rng, rows)
    Kf = m.K_f_full()
    K = m.geometric_stiffness(q, f_c, f_e)

    def bracket(x, wr):
        return m.static_torque(x, wr) - Kf @ x

    fd_total = _fd(lambda x: bracket(x, [(m.support_frame, f_c), (m.task_frame, f_e)]), q)
    _assert_close_rel(K.total, fd_total, 1e-5, "K_geo total")
    # the parts one by one
    fd_g = _fd(m.gravity, q)
    _assert_close_rel(K.gravity, fd_g, 1e-5, "K_geo gravity")
    fd_c = _fd(lambda x: bracket(x, [(m.support_frame, f_c)]), q) - fd_g
    fd_e = _fd(lambda x: bracket(x, [(m.task_frame, f_e)]), q) - fd_g
    _assert_close_rel(K.contact, fd_c, 1e-5, "K_geo contact")
    _assert_close_rel(K.task, fd_e, 1e-5, "K_geo task")
    # the contact force lives on the left arm and the base: the right arm's columns are zero
    right = [i for i, n in enumerate(m.joint_names) if n.startswith("right")]
    assert np.abs(K.contact[:, right]).max() < 1e-12
    assert np.abs(K.contact[right, :]).max() < 1e-12


def test_geometric_stiffness_without_wrenches_is_gravity(dual_panda):
    m = dual_panda
    q = random_q(m, np.random.default_rng(5))
    K = m.geometric_stiffness(q, None, np.zeros(3))
    np.testing.assert_array_equal(K.contact, 0.0)
    np.testing.assert_array_equal(K.task, 0.0)
    _assert_close_rel(K.total, _fd(m.gravity, q), 1e-5, "gravity only")


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("which", ("support", "task"))
def test_jacobian_matches_finite_differences(dual_panda, seed, which):
    m = dual_panda
    q = random_q(m, np.random.default_rng(seed))
    frame = m.support_frame if which == "support" else m.task_frame

    J6 = m.jacobian(q, frame, 6)
    J3 = m.jacobian(q, frame, 3)
    assert J6.shape == (6, m.nv) and J3.shape == (3, m.nv)
    np.testing.assert_array_equal(J3, J6[:3])

    fd_lin = _fd(lambda x: m.placement(x, frame).translation.copy(), q)
    ang = []
    for k in range(m.nv):
        e = np.zeros(m.nv)
        e[k] = H
        Rp = m.placement(q + e, frame).rotation
        Rm = m.placement(q - e, frame).rotation
        ang.append(pin.log3(Rp @ Rm.T) / (2 * H))  # world-aligned angular velocity
    fd_ang = np.array(ang).T
    np.testing.assert_allclose(J3, fd_lin, atol=1e-7)
    np.testing.assert_allclose(J6[3:], fd_ang, atol=1e-7)


def _rnea_fext(m, q, wrenches):
    """External forces on the robot (``-w``, the environment's reaction) in the local frames of
    the parent joints, built from the world placement of the joints (not of the frames)."""
    model, data = m.model, m.data
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for frame, w in wrenches:
        p = data.oMf[frame].translation
        f, mom = np.asarray(w[:3]), np.asarray(w[3:])
        # the wrench at the world origin, world axes
        f_world = pin.Force(-f, -(mom + np.cross(p, f)))
        j = model.frames[frame].parentJoint
        fext[j] = fext[j] + data.oMi[j].actInv(f_world)
    return fext


@pytest.mark.parametrize("seed", SEEDS)
def test_static_torque_matches_rnea_with_external_forces(dual_panda, seed):
    m = dual_panda
    rng = np.random.default_rng(seed)
    q = random_q(m, rng)
    w_c, w_e = _wrench(rng, 6), _wrench(rng, 6)
    wrenches = [(m.support_frame, w_c), (m.task_frame, w_e)]
    fext = _rnea_fext(m, q, wrenches)
    zero = np.zeros(m.nv)
    tau_rnea = np.array(pin.rnea(m.model, m.model.createData(), q, zero, zero, fext))
    tau_rnea[m.flex_idx] += m.spec.K_f @ q[m.flex_idx]
    np.testing.assert_allclose(m.static_torque(q, wrenches), tau_rnea, atol=1e-9, rtol=1e-10)
    # 3-row wrenches are pure forces at the frame origin
    f_only = [(m.support_frame, w_c[:3]), (m.task_frame, w_e[:3])]
    fext3 = _rnea_fext(m, q, [(fr, np.concatenate([w[:3], np.zeros(3)])) for fr, w in wrenches])
    tau3 = np.array(pin.rnea(m.model, m.model.createData(), q, zero, zero, fext3))
    tau3[m.flex_idx] += m.spec.K_f @ q[m.flex_idx]
    np.testing.assert_allclose(m.static_torque(q, f_only), tau3, atol=1e-9, rtol=1e-10)


def test_static_torque_sign_convention(tiny):
    """The robot pushing +x on the environment at the tool loads r_x with +f (tau = +J^T f)."""
    q = np.zeros(tiny.nv)
    g = tiny.gravity(q)
    tau = tiny.static_torque(q, [(tiny.task_frame, np.array([7.0, 0.0, 0.0]))])
    names = tiny.joint_names
    assert tau[names.index("r_x")] - g[names.index("r_x")] == pytest.approx(7.0)
    assert tau[names.index("flex_x")] == pytest.approx(7.0)


def test_following_force_derivative_differs_from_world_fixed(dual_panda):
    """Why the correction in ``geometric_stiffness`` exists: pinocchio's
    ``computeStaticTorqueDerivatives`` lets the local force follow the body; a wall's force is
    fixed in the world. For a 12 N tool force the two derivatives differ by more than 1e-3."""
    m = dual_panda
    rng = np.random.default_rng(3)
    q = random_q(m, rng)
    f_e = np.array([12.0, 0.0, 0.0])
    fext = _rnea_fext(m, q, [(m.task_frame, np.concatenate([f_e, np.zeros(3)]))])
    data = m.model.createData()
    following = np.array(pin.computeStaticTorqueDerivatives(m.model, data, q, fext))
    Kf = m.K_f_full()
    world_fixed = _fd(lambda x: m.static_torque(x, [(m.task_frame, f_e)]) - Kf @ x, q)
    assert np.abs(following - world_fixed).max() > 1e-3
    # and the library's K_geo is the world-fixed one
    K = m.geometric_stiffness(q, None, f_e).total
    _assert_close_rel(K, world_fixed, 1e-5, "K_geo with world-fixed tool force")


def test_K_f_full_and_embed_actuated(dual_panda):
    m = dual_panda
    Kf = m.K_f_full()
    np.testing.assert_array_equal(Kf[np.ix_(m.flex_idx, m.flex_idx)], m.spec.K_f)
    assert np.count_nonzero(Kf) == np.count_nonzero(m.spec.K_f)
    rng = np.random.default_rng(0)
    K_a = rng.normal(size=(m.n_a, m.n_a))
    E = m.embed_actuated(K_a)
    np.testing.assert_array_equal(E[np.ix_(m.act_idx, m.act_idx)], K_a)
    np.testing.assert_array_equal(E[m.flex_idx], 0.0)
    np.testing.assert_array_equal(E[:, m.flex_idx], 0.0)
    # tau_lim: Panda efforts 87 / 12 N m
    np.testing.assert_array_equal(m.tau_lim, [87.0] * 4 + [12.0] * 3 + [87.0] * 4 + [12.0] * 3)


@pytest.mark.parametrize("with_contact", [True, False])
def test_one_pass_geometric_stiffness_equals_the_sum_of_its_parts(dual_panda, with_contact):
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = np.clip(dual_panda.neutral() + 0.5 * rng.standard_normal(dual_panda.nv), dual_panda.q_lower, dual_panda.q_upper)
        f_c = rng.normal(0, 40, 6) if with_contact else None
        f_e = rng.normal(0, 30, 6)
        parts = dual_panda.geometric_stiffness(q, f_c, f_e)
        total = dual_panda.geometric_stiffness_total(q, f_c, f_e)
        np.testing.assert_allclose(total, parts.total, atol=1e-9 * np.abs(parts.total).max())
        # the kinematics left behind are those of q (the optimisers read Jacobians from them)
        np.testing.assert_allclose(dual_panda.current_jacobian(dual_panda.task_frame, 6),
                                   dual_panda.jacobian(q, dual_panda.task_frame, 6), atol=1e-12)


def test_static_torque_leaves_the_frame_placements_of_q(dual_panda):
    q = dual_panda.neutral() + 0.2
    dual_panda.static_torque(q, [(dual_panda.task_frame, np.ones(6))])
    placed = dual_panda.data.oMf[dual_panda.task_frame].translation.copy()
    np.testing.assert_allclose(placed, dual_panda.placement(q, dual_panda.task_frame).translation, atol=1e-14)
