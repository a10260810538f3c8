"""RobotModel (wrenchplan/model.py) on a small mixed robot, checked exactly (issue 27).

The robot (written below, no meshes) has seven 1-DoF joints in two branches, with every kind
of joint pinocchio builds from a URDF: prismatic along x, y, z (``JointModelPX/PY/PZ``) and
along an unaligned axis, and revolute joints about z, y, x. The spec lists its flexible and
actuated joints *out of* pinocchio's q order, so a limit override, ``S_f``, ``S_a`` or a torque
row landing on the wrong index changes a number. Every error of a bad spec is checked by its
full text, its file and its key: the CLI prints exactly these (``wrenchplan/errors.py``).
"""

from __future__ import annotations

import pathlib
from pathlib import Path

import numpy as np
import pytest

from wrenchplan.errors import FrameNotFound, InputError, JointNotFound
from wrenchplan.model import RobotModel, _world_fixed_correction, joint_path
from wrenchplan.spec.robot_spec import RobotSpec
from finite_differences import central_jacobian as _fd

SOURCE = "robots/mix_exact.yaml"


def _link(name, mass=None, com="0 0 0"):
    if mass is None:
        return f'<link name="{name}"/>'
    return (f'<link name="{name}"><inertial><origin xyz="{com}" rpy="0 0 0"/><mass value="{mass}"/>'
            '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>')


def _joint(name, kind, parent, child, xyz, axis=None, lo=None, hi=None, effort=None, rpy="0 0 0"):
    s = (f'<joint name="{name}" type="{kind}"><origin xyz="{xyz}" rpy="{rpy}"/>'
         f'<parent link="{parent}"/><child link="{child}"/>')
    if axis:
        s += f'<axis xyz="{axis}"/>'
    if lo is not None:
        s += f'<limit lower="{lo}" upper="{hi}" effort="{effort}" velocity="1.0"/>'
    elif effort is not None:
        s += f'<limit effort="{effort}" velocity="1.0"/>'
    return s + "</joint>"


def _urdf(a1_kind="revolute", hand="hand"):
    """The mixed robot. Joint ids (pinocchio, depth first): fx 1, a1 2, a2 3, a3 4, b1 5, b2 6,
    b3 7; q index = id - 1. a2's limits exclude 0 from below, a3's from above."""
    a1_limits = (-2.0, 2.0) if a1_kind != "continuous" else (None, None)
    return "\n".join([
        '<?xml version="1.0" ?>', '<robot name="mix">',
        _link("world"),
        _link("base", 2.0, "0.01 0.02 0.1"),
        _joint("fx", "prismatic", "world", "base", "0 0 0", "1 0 0", -0.05, 0.05, 0),
        _link("l1", 1.0, "0.1 0 0"),
        _joint("a1", a1_kind, "base", "l1", "0 0 0.3", "0 0 1", *a1_limits, effort=50),
        _link("l2", 0.8, "0.15 0.01 0"),
        _joint("a2", "prismatic", "l1", "l2", "0.2 0 0", "0 1 0", 0.1, 0.4, 80),
        _link("l3", 0.6, "0.05 0 0.02"),
        _joint("a3", "revolute", "l2", "l3", "0.3 0 0", "0 1 0", -1.5, -0.5, 30, rpy="0.1 0.2 0.3"),
        _link("tool"),
        _joint("tool_joint", "fixed", "l3", "tool", "0.1 0 0.05"),
        _link("m1", 0.7, "0 0 0.05"),
        _joint("b1", "prismatic", "base", "m1", "-0.2 0 0.1", "0 0 1", -0.3, 0.3, 120),
        _link("m2", 0.5, "0 0.05 0"),
        _joint("b2", "prismatic", "m1", "m2", "0 0 0.1", "0.6 0.8 0", -0.2, 0.2, 60),
        _link("m3", 0.4, "0 0 0.1"),
        _joint("b3", "revolute", "m2", "m3", "0 0.1 0", "1 0 0", -3.0, 3.0, 20),
        _link(hand),
        _joint("hand_joint", "fixed", "m3", hand, "0 0 0.2", rpy="0.3 -0.2 0.1"),
        "</robot>"])


URDF = _urdf()
JOINTS = ["fx", "a1", "a2", "a3", "b1", "b2", "b3"]                  # pinocchio (q) order
LINKS = ["world", "base", "l1", "l2", "l3", "tool", "m1", "m2", "m3", "hand"]  # BODY frames
FLEX = ("b1", "fx")                                                  # q indices 4, 0
ACT = ("b3", "a2", "a1", "b2", "a3")                                 # q indices 6, 2, 1, 5, 3
K_F = np.array([[300.0, 20.0], [10.0, 200.0]])                       # not symmetric, PD sym part


def _spec(**over) -> RobotSpec:
    kw = dict(name="mix", urdf=Path("mix.urdf"), package_dirs=(), flexible_joints=FLEX, K_f=K_F,
              B_f=np.zeros((2, 2)), actuated_joints=ACT, support_frame="hand", task_frame="tool",
              source=SOURCE, urdf_text=URDF)
    kw.update(over)
    return RobotSpec(**kw)


@pytest.fixture()  # built per test: each test that reads a construction result is its own check (mutmut)
def mix() -> RobotModel:
    """The mixed robot with a position override on a3 and b2 and torque overrides on a1, a3
    (neither the first joint of q nor of the actuated list)."""
    return RobotModel(_spec(position_limits={"a3": (-1.2, -0.6), "b2": (-0.15, 0.1)},
                            torque_limits={"a1": (-7.0, 9.0), "a3": (-4.0, 2.0)}))


def _q(seed=3):
    rng = np.random.default_rng(seed)
    lo = np.array([-0.05, -2.0, 0.1, -1.2, -0.3, -0.15, -3.0])
    hi = np.array([0.05, 2.0, 0.4, -0.6, 0.3, 0.1, 3.0])
    return rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))


def _raises(exc_type, spec):
    with pytest.raises(exc_type) as info:
        RobotModel(spec)
    return info.value


# ----------------------------------------------------------------- joint tree and kinds
def test_joint_path_on_a_stub_tree_stops_before_the_universe():
    """``joint_path`` walks ``parents`` up to, without, joint 0, nearest first, and never reads
    the universe's own parent (the stub has none: reading it would raise)."""
    class Stub:
        parents = {1: 0, 2: 1, 3: 2, 4: 1}

    assert joint_path(Stub, 3) == (3, 2, 1)
    assert joint_path(Stub, 4) == (4, 1)
    assert joint_path(Stub, 1) == (1,)
    assert joint_path(Stub, 0) == ()


def test_joint_path_on_the_two_branches(mix):
    """The chains of the mixed robot, hand-read from the URDF (ids fx 1 ... b3 7)."""
    m = mix.model
    assert list(m.names)[1:] == JOINTS
    assert joint_path(m, 4) == (4, 3, 2, 1)          # a3 <- a2 <- a1 <- fx
    assert joint_path(m, 7) == (7, 6, 5, 1)          # b3 <- b2 <- b1 <- fx
    assert joint_path(m, 1) == (1,)
    assert joint_path(m, 0) == ()
    assert joint_path(m, m.frames[mix.task_frame].parentJoint) == (4, 3, 2, 1)


def test_is_prismatic_for_every_joint_kind(mix):
    """Prismatic along x, y, z and an unaligned axis are prismatic; revolute about z, y, x are
    not. The torque units of the actuated joints follow, in the spec's order."""
    expected = {"fx": True, "a1": False, "a2": True, "a3": False, "b1": True, "b2": True, "b3": False}
    assert {n: mix.is_prismatic(n) for n in JOINTS} == expected
    assert mix.torque_units == ("N m", "N", "N m", "N", "N m")       # b3, a2, a1, b2, a3


# ------------------------------------------------------------------- indices and limits
def test_selection_indices_follow_the_spec_order(mix):
    """``flex_idx``/``act_idx`` (``S_f``, ``S_a`` of docs/method.md) are integer q indices in the
    order of the spec lists, not of q."""
    np.testing.assert_array_equal(mix.flex_idx, [4, 0])
    np.testing.assert_array_equal(mix.act_idx, [6, 2, 1, 5, 3])
    assert mix.flex_idx.dtype.kind == "i" and mix.act_idx.dtype.kind == "i"
    assert (mix.nv, mix.n_f, mix.n_a) == (7, 2, 5)
    assert mix.joint_names == tuple(JOINTS)


def test_limit_overrides_land_on_their_own_joint(mix):
    """Position overrides of a3 (q index 3) and b2 (5), torque overrides of a1 (actuated row 2)
    and a3 (row 4); every other bound is the URDF's (torque: +/- effort)."""
    np.testing.assert_array_equal(mix.q_lower, [-0.05, -2.0, 0.1, -1.2, -0.3, -0.15, -3.0])
    np.testing.assert_array_equal(mix.q_upper, [0.05, 2.0, 0.4, -0.6, 0.3, 0.1, 3.0])
    np.testing.assert_array_equal(mix.tau_min, [-20.0, -80.0, -7.0, -60.0, -4.0])
    np.testing.assert_array_equal(mix.tau_max, [20.0, 80.0, 9.0, 60.0, 2.0])
    np.testing.assert_array_equal(mix.tau_lim, [20.0, 80.0, 8.0, 60.0, 3.0])    # thesis 3.30


def test_limit_arrays_are_read_only(mix):
    """The limits are shared by every solver of the model: writing into them is refused."""
    for arr in (mix.q_lower, mix.q_upper, mix.tau_min, mix.tau_max):
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = 123.0


def test_neutral_is_clipped_into_the_limits(mix):
    """pinocchio's neutral is q = 0; a2's limits [0.1, 0.4] lie above it, a3's (overridden)
    [-1.2, -0.6] below it: both are clipped to the nearest bound."""
    np.testing.assert_array_equal(mix.neutral(), [0.0, 0.0, 0.1, -0.6, 0.0, 0.0, 0.0])


def test_neutral_clips_to_the_urdf_limits_without_overrides():
    """Without overrides a3 is clipped to its URDF upper bound -0.5."""
    model = RobotModel(_spec())
    np.testing.assert_array_equal(model.neutral(), [0.0, 0.0, 0.1, -0.5, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(model.tau_min, [-20.0, -80.0, -50.0, -60.0, -30.0])


# --------------------------------------------------------------------- S_f K_f, S_a K_a
def test_K_f_full_is_S_f_K_f_S_f_T_read_only_and_built_once(mix):
    """``S_f K_f S_f^T`` (3.15) by hand: K_f[i, j] sits at (flex_idx[i], flex_idx[j]); the
    matrix is read-only and the same object on every call ("built once")."""
    expected = np.zeros((7, 7))
    idx = [4, 0]
    for i in range(2):
        for j in range(2):
            expected[idx[i], idx[j]] = K_F[i, j]
    K = mix.K_f_full()
    np.testing.assert_array_equal(K, expected)
    assert K[4, 0] == 20.0 and K[0, 4] == 10.0
    assert not K.flags.writeable
    with pytest.raises(ValueError):
        K[1, 1] = 1.0
    assert mix.K_f_full() is K


def test_embed_actuated_is_S_a_K_a_S_a_T(mix):
    """``S_a K_a S_a^T`` (3.15) by hand, for an integer list and then a second, float matrix
    (the index cache must not keep the first matrix's values)."""
    idx = [6, 2, 1, 5, 3]
    for K_a in ([[5 * i + j + 1 for j in range(5)] for i in range(5)],
                np.random.default_rng(0).normal(size=(5, 5))):
        expected = np.zeros((7, 7))
        for i in range(5):
            for j in range(5):
                expected[idx[i], idx[j]] = K_a[i][j]
        out = mix.embed_actuated(K_a)
        np.testing.assert_array_equal(out, expected)
        assert out.dtype == np.float64


def test_embed_actuated_rejects_a_wrong_shape(mix):
    """The shape error names the expected and the given shape."""
    with pytest.raises(ValueError) as info:
        mix.embed_actuated(np.eye(4))
    assert str(info.value) == "K_a must be 5x5, got (4, 4)"


def test_robot_without_flexible_joints():
    """n_f = 0: integer (empty) ``flex_idx``, ``S_f K_f S_f^T = 0`` and (E) is g + J^T w
    (fx, effort 0 in the URDF, needs a torque override to be actuated)."""
    model = RobotModel(_spec(flexible_joints=(), K_f=np.zeros((0, 0)), B_f=np.zeros((0, 0)),
                             actuated_joints=tuple(JOINTS), torque_limits={"fx": (-100.0, 100.0)}))
    assert model.flex_idx.dtype.kind == "i" and model.flex_idx.shape == (0,)
    np.testing.assert_array_equal(model.act_idx, range(7))
    np.testing.assert_array_equal(model.K_f_full(), np.zeros((7, 7)))
    q = _q()
    w = np.array([1.0, -2.0, 3.0])
    tau = model.static_torque(q, [(model.task_frame, w)])
    np.testing.assert_allclose(tau, model.gravity(q) + model.jacobian(q, model.task_frame, 3).T @ w,
                               rtol=0, atol=1e-12)


def test_robot_without_actuated_joints():
    """n_a = 0: integer (empty) ``act_idx``, empty torque limits, ``S_a K_a S_a^T = 0``."""
    model = RobotModel(_spec(flexible_joints=tuple(JOINTS), K_f=100.0 * np.eye(7), B_f=np.eye(7),
                             actuated_joints=()))
    assert model.act_idx.dtype.kind == "i" and model.act_idx.shape == (0,)
    assert model.tau_min.shape == (0,) and model.tau_max.shape == (0,)
    np.testing.assert_array_equal(model.embed_actuated(np.zeros((0, 0))), np.zeros((7, 7)))


# ---------------------------------------------------------------- statics and K_geo
def test_static_torque_is_the_left_hand_side_of_E(mix):
    """(E): g + S_f K_f q_f + J_c^T f_c + J_e^T f_e, assembled here row by row."""
    q = _q()
    f_c = np.array([3.0, -1.0, 2.0, 0.5, 0.2, -0.1])
    f_e = [4, 1, -2]                                         # integers: a 3-row force
    tau = mix.static_torque(q, [(mix.support_frame, f_c), (mix.task_frame, f_e)])
    Jc = mix.jacobian(q, mix.support_frame)
    Je = mix.jacobian(q, mix.task_frame, 3)
    expected = mix.gravity(q) + Jc.T @ f_c + Je.T @ np.array([4.0, 1.0, -2.0])
    qf = [q[4], q[0]]
    expected[4] += K_F[0, 0] * qf[0] + K_F[0, 1] * qf[1]
    expected[0] += K_F[1, 0] * qf[0] + K_F[1, 1] * qf[1]
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12)


def test_world_fixed_correction_equals_the_cross_product_sums():
    """``J_lin^T [f]x J_ang + J_ang^T [m]x J_ang`` entry by entry with ``np.cross``:
    entry (i, j) is ``J_lin[:, i] . (f x J_ang[:, j]) + J_ang[:, i] . (m x J_ang[:, j])``."""
    rng = np.random.default_rng(4)
    J = rng.normal(size=(6, 5))
    w6 = np.array([2.0, -3.0, 5.0, 0.7, -1.1, 0.4])
    out = _world_fixed_correction(J, w6)
    expected = np.zeros((5, 5))
    for i in range(5):
        for j in range(5):
            expected[i, j] = (J[:3, i] @ np.cross(w6[:3], J[3:, j]) + J[3:, i] @ np.cross(w6[3:], J[3:, j]))
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)


def _bracket(model, wr):
    """``g + sum J^T w`` with the wrenches held fixed in the world: (E) without ``S_f K_f q_f``."""
    return lambda x: model.static_torque(x, wr) - model.K_f_full() @ x


def test_geometric_stiffness_matches_finite_differences_on_the_mixed_robot(mix):
    """K_geo (thesis 3.16, docs/method.md): each part against central differences of (E) with
    the wrenches fixed in the world, on rotated frames and an unaligned prismatic joint."""
    q = _q(7)
    f_c = np.array([3.0, -1.0, 2.0, 0.5, 0.2, -0.1])
    f_e = np.array([4.0, 1.0, -2.0])
    K = mix.geometric_stiffness(q, f_c, f_e)
    fd_g = _fd(mix.gravity, q)
    fd_c = _fd(_bracket(mix, [(mix.support_frame, f_c)]), q) - fd_g
    fd_e = _fd(_bracket(mix, [(mix.task_frame, f_e)]), q) - fd_g
    np.testing.assert_allclose(K.gravity, fd_g, rtol=0, atol=1e-6)
    np.testing.assert_allclose(K.contact, fd_c, rtol=0, atol=1e-6)
    np.testing.assert_allclose(K.task, fd_e, rtol=0, atol=1e-6)
    assert np.abs(K.contact).max() > 0.1 and np.abs(K.task).max() > 0.1


def test_geometric_stiffness_total_at_a_new_q_after_another_pass(mix):
    """``geometric_stiffness_total`` at q2 right after a kinematics pass at q1 is the K_geo of
    q2 (it recomputes the kinematics itself), equal to the finite differences at q2."""
    q1, q2 = _q(1), _q(2)
    f_c = np.array([3.0, -1.0, 2.0, 0.5, 0.2, -0.1])
    f_e = np.array([4.0, 1.0, -2.0, 0.3, 0.0, 0.6])
    fd = _fd(_bracket(mix, [(mix.support_frame, f_c), (mix.task_frame, f_e)]), q2)
    mix.static_torque(q1, [(mix.support_frame, f_c)])
    Kt = mix.geometric_stiffness_total(q2, f_c, f_e)
    np.testing.assert_allclose(Kt, fd, rtol=0, atol=1e-6)
    mix.geometric_stiffness_total(q1, f_c, None)
    np.testing.assert_allclose(mix.geometric_stiffness_total(q2, f_c, f_e), Kt, rtol=0, atol=1e-12)


def test_geometric_stiffness_total_after_a_bad_wrench_is_that_of_a_fresh_model(mix):
    """A wrench of 7 entries is refused (ValueError) after the support force was already put
    on the reused force vector: the next valid call must not carry it (it did: the support
    force counted twice, up to 1.6 N m/rad off on this robot)."""
    q = _q(4)
    f_c, f_e = np.array([3.0, -1.0, 2.0]), np.array([4.0, 1.0, -2.0, 0.3, 0.0, 0.6])
    fresh = mix.geometric_stiffness_total(q, f_c, f_e)
    with pytest.raises(ValueError):
        mix.geometric_stiffness_total(q, f_c, np.ones(7))
    np.testing.assert_allclose(mix.geometric_stiffness_total(q, f_c, f_e), fresh, rtol=0, atol=1e-12)


@pytest.mark.parametrize("f_c, f_e", [(None, None), (np.zeros(3), None), (None, np.zeros(6)),
                                      ([0, 0, 0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])])
def test_geometric_stiffness_without_wrenches_is_the_gravity_part(mix, f_c, f_e):
    """No (or zero) wrench: the contact and task parts are (7, 7) zeros and the total, by
    either method, is dg/dq (central differences of g)."""
    q = _q(5)
    K = mix.geometric_stiffness(q, f_c, f_e)
    for part in (K.contact, K.task):
        assert part.shape == (7, 7)
        np.testing.assert_array_equal(part, 0.0)
    np.testing.assert_allclose(K.gravity, _fd(mix.gravity, q), rtol=0, atol=1e-6)
    Kt = mix.geometric_stiffness_total(q, f_c, f_e)
    assert isinstance(Kt, np.ndarray) and Kt.dtype == np.float64 and Kt.shape == (7, 7)
    np.testing.assert_allclose(Kt, K.gravity, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ errors of the spec
def test_unreadable_urdf_file_names_file_and_key(tmp_path):
    """A URDF path that does not exist: the OS error is passed on, under key ``urdf``."""
    path = tmp_path / "nope.urdf"
    err = _raises(InputError, _spec(urdf=path, urdf_text=None))
    reason = f"pinocchio cannot load the URDF: [Errno 2] No such file or directory: '{path}'"
    assert (err.reason, err.file, err.key) == (reason, SOURCE, "urdf")
    assert str(err) == f"{SOURCE}: key 'urdf': {reason}"


def test_malformed_urdf_text_names_file_and_key():
    """Text pinocchio cannot parse: the message starts with the fixed sentence and adds
    pinocchio's own words."""
    err = _raises(InputError, _spec(urdf_text="<robot name='broken'><link name="))
    prefix = "pinocchio cannot load the URDF: "
    assert err.reason.startswith(prefix) and len(err.reason) > len(prefix)
    assert (err.file, err.key) == (SOURCE, "urdf")
    assert str(err) == f"{SOURCE}: key 'urdf': {err.reason}"


def test_urdf_file_is_read_as_utf8_whatever_the_locale(tmp_path, monkeypatch):
    """The URDF file is decoded as UTF-8 even where the locale's encoding is another one
    (simulated: ``read_text`` without an encoding decodes Latin-1, as on such a platform), so
    a non-ASCII link name is found."""
    path = tmp_path / "mix.urdf"
    path.write_bytes(_urdf(hand="hand_\u00fc").encode("utf-8"))
    original = pathlib.Path.read_text

    def locale_read_text(self, encoding=None, errors=None):
        return original(self, encoding=encoding or "latin-1", errors=errors)

    monkeypatch.setattr(pathlib.Path, "read_text", locale_read_text)
    model = RobotModel(_spec(urdf=path, urdf_text=None, support_frame="hand_\u00fc"))
    assert model.model.frames[model.support_frame].name == "hand_\u00fc"


def test_continuous_joint_is_refused():
    """A continuous joint has nq = 2, nv = 1: refused under key ``urdf``."""
    err = _raises(InputError, _spec(urdf_text=_urdf(a1_kind="continuous")))
    reason = "only 1-DoF revolute or prismatic joints are supported (nq != nv)"
    assert (err.reason, err.file, err.key) == (reason, SOURCE, "urdf")
    assert str(err) == f"{SOURCE}: key 'urdf': {reason}"


@pytest.mark.parametrize("key", ["flexible_joints", "actuated_joints"])
def test_unknown_joint_names_its_list(key):
    """A joint name not in the URDF: the error names the joint, the list key and the valid
    joints in q order."""
    over = {"flexible_joints": ("b1", "fz")} if key == "flexible_joints" else {"actuated_joints": ACT + ("zz",)}
    err = _raises(JointNotFound, _spec(**over))
    bad = "fz" if key == "flexible_joints" else "zz"
    assert (err.name, err.file, err.key, err.choices) == (bad, SOURCE, key, JOINTS)
    assert str(err) == (f"{SOURCE}: key '{key}': joint '{bad}' is not in the robot model "
                        "(valid: fx, a1, a2, a3, b1, b2, b3)")


def test_joint_both_flexible_and_actuated():
    """Joints in both lists are named, sorted, under ``actuated_joints``."""
    err = _raises(InputError, _spec(actuated_joints=ACT + ("fx", "b1")))
    reason = "joints both flexible and actuated: ['b1', 'fx']"
    assert (err.reason, err.file, err.key) == (reason, SOURCE, "actuated_joints")
    assert str(err) == f"{SOURCE}: key 'actuated_joints': {reason}"


def test_locked_joint_still_movable():
    """A locked joint must be fixed in the URDF text; a movable one is named."""
    err = _raises(InputError, _spec(locked_joints={"a2": 0.2}))
    reason = "locked joint 'a2' is still movable in the URDF"
    assert (err.reason, err.file, err.key) == (reason, SOURCE, "locked_joints")
    assert str(err) == f"{SOURCE}: key 'locked_joints': {reason}"


def test_joints_in_no_list_are_named_in_q_order():
    """Joints left out of every list are named (in q order) with the hint on the keys."""
    err = _raises(InputError, _spec(actuated_joints=("b3", "a2", "a1")))
    reason = ("joints named in none of flexible_joints, actuated_joints, locked_joints: ['a3', 'b2'] "
              "(list each under one of these keys; locked_joints takes {joint or glob pattern: value})")
    assert (err.reason, err.file, err.key) == (reason, SOURCE, "actuated_joints")
    assert str(err) == f"{SOURCE}: key 'actuated_joints': {reason}"


def test_K_f_of_the_wrong_shape():
    """K_f must be n_f x n_f; the message gives both shapes."""
    err = _raises(InputError, _spec(K_f=[[300.0]]))
    assert (err.reason, err.file, err.key) == ("K_f must be 2x2, got (1, 1)", SOURCE, "K_f")
    assert str(err) == f"{SOURCE}: key 'K_f': K_f must be 2x2, got (1, 1)"


@pytest.mark.parametrize("K_f", [
    [[-1.0, 0.0], [0.0, 1.0]],                 # one negative eigenvalue
    [[0.0, 0.0], [0.0, 1.0]],                  # an eigenvalue exactly 0: semi-definite only
    [[1.0, 0.7e308], [0.7e308, 1.0]],          # indefinite, entries near the float range
])
def test_K_f_not_positive_definite(K_f):
    """K_f must be positive definite (its symmetric part, formed without overflow)."""
    err = _raises(InputError, _spec(K_f=K_f))
    assert (err.reason, err.file, err.key) == ("K_f must be positive definite", SOURCE, "K_f")
    assert str(err) == f"{SOURCE}: key 'K_f': K_f must be positive definite"


@pytest.mark.parametrize("K_f", [[[0.5, 0.0], [0.0, 0.75]], [[1.0, 5.0], [-5.0, 1.0]]])
def test_K_f_positive_definite_is_accepted(K_f):
    """Small positive eigenvalues, or a large skew part on a PD symmetric part, are fine."""
    model = RobotModel(_spec(K_f=K_f))
    np.testing.assert_array_equal(model.K_f_full()[np.ix_([4, 0], [4, 0])], K_f)


@pytest.mark.parametrize("key", ["support_frame", "task_frame"])
def test_unknown_contact_frame_lists_the_links(key):
    """A frame not in the model: named, under its key, with the link (BODY) frames."""
    err = _raises(FrameNotFound, _spec(**{key: "nowhere"}))
    assert (err.name, err.file, err.key, err.choices) == ("nowhere", SOURCE, key, LINKS)
    assert str(err) == (f"{SOURCE}: key '{key}': frame 'nowhere' is not in the robot model (link frames "
                        "listed) (valid: " + ", ".join(LINKS) + ")")


def test_frame_id_default_key_and_lookup(mix):
    """``frame_id`` finds existing frames and, without a key, reports the key ``frame``."""
    assert mix.model.frames[mix.frame_id("l2")].name == "l2"
    assert mix.frame_id("hand") == mix.support_frame
    with pytest.raises(FrameNotFound) as info:
        mix.frame_id("l9")
    err = info.value
    assert (err.name, err.file, err.key, err.choices) == ("l9", SOURCE, "frame", LINKS)
    assert str(err).startswith(f"{SOURCE}: key 'frame': frame 'l9' is not in the robot model")


def test_position_limit_of_an_unknown_joint():
    """A position override of a joint not in the model names it and the valid joints."""
    err = _raises(JointNotFound, _spec(position_limits={"a2": (0.2, 0.3), "zz": (0.0, 1.0)}))
    assert (err.name, err.file, err.key, err.choices) == ("zz", SOURCE, "position_limits", JOINTS)
    assert str(err) == (f"{SOURCE}: key 'position_limits': joint 'zz' is not in the robot model "
                        "(valid: fx, a1, a2, a3, b1, b2, b3)")


def test_torque_limit_of_a_joint_that_is_not_actuated():
    """A torque override of a flexible joint names it and the actuated joints (spec order)."""
    err = _raises(JointNotFound, _spec(torque_limits={"a1": (-1.0, 1.0), "fx": (-1.0, 1.0)}))
    assert (err.name, err.file, err.key, err.choices) == ("fx", SOURCE, "torque_limits", list(ACT))
    assert str(err) == (f"{SOURCE}: key 'torque_limits': joint 'fx' is not in the robot model "
                        "(valid: b3, a2, a1, b2, a3)")


@pytest.mark.parametrize("limits, bad", [
    ({"a1": (5.0, 5.0)}, "['a1']"),                                  # max == min is empty
    ({"a3": (3.0, -3.0), "a2": (1.0, 1.0), "b3": (-1.0, 1.0)}, "['a2', 'a3']"),
])
def test_empty_torque_limits(limits, bad):
    """Empty torque ranges (max <= min) are named in the actuated order."""
    err = _raises(InputError, _spec(torque_limits=limits))
    reason = f"torque limits empty (max <= min) for {bad}"
    assert (err.reason, err.file, err.key) == (reason, SOURCE, "torque_limits")
    assert str(err) == f"{SOURCE}: key 'torque_limits': {reason}"
