"""Exact values of four small parts of the numerical core (issue 27): the singular-stage
guard of the passive decomposition (thesis eq. 2.12), the vertex check when one half of
the contact part is absent (3.22/3.25), the precision the vertex check works in, and the
clearance joined by :func:`wrenchplan.verdict.judge`.

Each test compares with a number written here by hand: the determinant threshold at the
exact float ``1e-9``, the user-facing error text, the torque slacks of (3.22) computed
one vertex at a time, the state-problem text of a too-close pair.
"""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.contacts import FrictionContact
from wrenchplan.errors import NumericalError
from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.mast.decomposition import null_basis
from wrenchplan.mast.robot import MastRobot, default_robot_path
from wrenchplan.spec.task_spec import Margins
from wrenchplan.statics.feasibility import check_response, vertex_slacks
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.verdict import judge

SINGULAR = "the stage cannot move x_s (J_stage singular): stage radius zero?"
NORMAL = np.array([0.0, 0.0, 1.0])


# -- null_basis: the J_stage determinant guard ------------------------------------------------------

@pytest.fixture(scope="module")
def robot():
    return MastRobot(read_robot_spec(default_robot_path()))


@pytest.fixture(scope="module")
def J_h(robot):
    """The real ``J_h = [J_mast, J_stage, 0]`` (eq. 2.11) at a regular stage pose."""
    return robot.J_h(robot.configuration(stage=(0.2, 0.1)))


def _with_stage_det(robot, J_h, a):
    """``J_h`` brought to ``J_stage = diag(a, 1)`` by a row operation (the same null space:
    ``J_stage^-1 J_mast`` is that of ``a = 1``); its ``|det J_stage|`` is ``|a|`` up to the
    rounding of ``np.linalg.det`` (``exp`` of the summed ``log |u_ii|`` of the LU)."""
    J = np.array(J_h, dtype=float)
    J[:, robot.mast] = np.linalg.solve(np.asarray(J_h)[:, robot.stage], np.asarray(J_h)[:, robot.mast])
    J[:, robot.stage] = np.eye(2)
    J[0] *= a
    return J


def _check_basis(robot, J_h, D):
    """``D`` is the basis of eq. 2.12 of the unscaled Jacobian: orthonormal, ``J_h D = 0``,
    the arm block the identity, and equal to the basis built at ``J_stage = I``."""
    n = robot.nv
    ref = null_basis(robot, _with_stage_det(robot, J_h, 1.0))
    assert D.shape == (n, n - 2)
    np.testing.assert_allclose(D, ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(D.T @ D, np.eye(n - 2), atol=1e-9)
    np.testing.assert_allclose(J_h @ D, 0.0, atol=1e-9)
    np.testing.assert_array_equal(D[np.ix_(robot.arms, np.arange(12, n - 2))], np.eye(14))   # arms untouched


def test_the_guard_on_either_side_of_1e_9(robot, J_h):
    """Real determinants a hair on either side: ``J_stage = diag(1e-9, 1)`` has
    ``det = 1.0000000000000007e-9`` (kept, the basis is that of the unscaled Jacobian);
    ``diag(9.99999999999997e-10, 1)`` has ``det = 9.999999999999972e-10`` (refused with the
    user's message, either sign)."""
    J = _with_stage_det(robot, J_h, 1e-9)
    assert np.linalg.det(J[:, robot.stage]) == 1.0000000000000007e-9
    _check_basis(robot, J_h, null_basis(robot, J))
    for a in (9.99999999999997e-10, -9.99999999999997e-10):
        J = _with_stage_det(robot, J_h, a)
        assert abs(np.linalg.det(J[:, robot.stage])) == 9.999999999999972e-10
        with pytest.raises(NumericalError) as err:
            null_basis(robot, J)
        assert type(err.value) is NumericalError and str(err.value) == SINGULAR


@pytest.mark.parametrize("a", [1e-12, 0.0])
def test_a_stage_determinant_below_1e_9_raises_the_users_message(robot, J_h, a):
    """Far below the threshold and at a zero stage radius (``det = 0``) the decomposition
    stops with the exact message the CLI prints (one line, class ``NumericalError``)."""
    with pytest.raises(NumericalError) as err:
        null_basis(robot, _with_stage_det(robot, J_h, a))
    assert type(err.value) is NumericalError
    assert str(err.value) == SINGULAR and err.value.args == (SINGULAR,)


def test_a_stage_with_a_dead_direction_raises_the_users_message(robot, J_h):
    """A stage whose two joints move ``x_s`` along the same line (rank 1, e.g. radius zero):
    the exact message, not a ``LinAlgError`` from the solve."""
    J = np.array(J_h, dtype=float)
    J[:, robot.stage] = np.array([[0.3, 0.6], [0.1, 0.2]])
    with pytest.raises(NumericalError) as err:
        null_basis(robot, J)
    assert str(err.value) == SINGULAR


# -- vertex_slacks: "no contact" when either the model or f_c0 is absent ----------------------------

def _setup():
    """Two actuated joints, a 2-row task wrench, a 3-row frictional support (as test_boundaries)."""
    box = TorqueBox(np.array([-10.0, -4.0]), np.array([10.0, 4.0]), ("j1", "j2"), ("N m", "N m"))
    B_tau = np.array([[2.0, 0.0], [1.0, 1.0]])
    B_c = np.array([[0.5, 0.0], [0.0, 0.0], [0.0, -1.0]])
    resp = VertexResponse(np.zeros(2), np.array([1.0, -1.0]), B_tau, np.array([0.0, 0.0, 20.0]), B_c)
    return box, resp, FrictionContact(3, NORMAL, mu=0.5)


def _torque_slacks_by_hand(dF, tau_a0, B_tau, box, m):
    """(3.22) one vertex and one joint at a time: ``[upper_1, lower_1, upper_2, lower_2]``."""
    rows = []
    for v in dF:
        row = []
        for i in range(len(tau_a0)):
            tau = tau_a0[i] + sum(B_tau[i, k] * v[k] for k in range(len(v)))
            g = m.wrench_ball * float(np.sqrt(sum(b * b for b in B_tau[i])))
            row += [box.tau_max[i] - m.torque - tau - g, tau - (box.tau_min[i] + m.torque) - g]
        rows.append(row)
    return np.array(rows)


@pytest.mark.parametrize("with_model, with_f_c0", [(True, False), (False, True), (False, False)])
def test_vertex_slacks_without_f_c0_or_without_the_model_are_the_torque_slacks(with_model, with_f_c0):
    """``contact``/``f_c0`` ``None`` means no contact (docstring of :func:`vertex_slacks`):
    a contact model given without ``f_c0`` (or ``f_c0`` without a model) gives exactly the
    ``2 n_a`` torque columns of (3.22), no contact column."""
    box, resp, contact = _setup()
    m = Margins(torque=0.25, contact=0.75, wrench_ball=0.2)
    dF = np.array([[1.0, 0.5], [-2.0, 1.0], [0.0, -3.0]])
    out = vertex_slacks(dF, resp.tau_a0, resp.B_tau, resp.f_c0 if with_f_c0 else None, resp.B_c if with_f_c0 else None,
                        box, m, contact if with_model else None)
    assert out.shape == (3, 4)
    np.testing.assert_allclose(out, _torque_slacks_by_hand(dF, resp.tau_a0, resp.B_tau, box, m), rtol=0, atol=1e-12)
    # the torque part of the full check is the same numbers
    full = vertex_slacks(dF, resp.tau_a0, resp.B_tau, resp.f_c0, resp.B_c, box, m, contact)
    assert full.shape == (3, 5)
    np.testing.assert_array_equal(out, full[:, :4])


# -- check_response: the check runs on the float64 vertices it reports -----------------------------

def test_the_reported_slacks_are_those_of_the_reported_float64_vertices():
    """Vertices given in extended precision (``np.longdouble``) are rounded to float64 once:
    the check reports float64 vertices, and its slacks, torques and contact wrenches are
    exactly those of these reported vertices (re-checking them reproduces every number),
    not of the unrounded input."""
    if np.finfo(np.longdouble).eps >= np.finfo(float).eps:
        pytest.skip("np.longdouble is float64 on this platform")
    box, resp, contact = _setup()
    m = Margins(torque=0.25, contact=0.75, wrench_ball=0.2)
    V = np.arange(1, 41, dtype=np.longdouble).reshape(20, 2) / np.longdouble(7) - np.longdouble(1.5)
    chk = check_response(V, resp, box, m, contact)
    V64 = np.asarray(V, dtype=np.float64)
    assert chk.vertices.dtype == np.float64
    np.testing.assert_array_equal(chk.vertices, V64)
    ref = check_response(V64, resp, box, m, contact)
    np.testing.assert_array_equal(chk.slacks, ref.slacks)
    np.testing.assert_array_equal(chk.tau_a, ref.tau_a)
    np.testing.assert_array_equal(chk.f_c, ref.f_c)
    # and those are (3.22) of the float64 vertices, by hand
    np.testing.assert_allclose(chk.slacks[:, :4], _torque_slacks_by_hand(V64, resp.tau_a0, resp.B_tau, box, m),
                               rtol=0, atol=1e-12)


# -- judge: the clearance argument is joined -------------------------------------------------------

def test_judge_joins_the_clearance_it_is_given():
    """``judge(check, problems, clearance)``: a too-close pair becomes a state problem after the
    given ones and makes a fitting set ``infeasible``; the record is kept on the verdict."""
    box, resp, contact = _setup()
    chk = check_response(np.array([[1.0, 0.5]]), resp, box, Margins(), contact)
    assert chk.fits
    cl = {"ran": True, "min_distance": 0.01, "required": 0.02, "pair": ["l5", "support"], "kind": "robot-support",
          "collisions": []}
    v = judge(chk, ("pose 2 mm off",), cl)
    assert v.state_problems == ("pose 2 mm off", "clearance: l5 / support (robot-support) 10.0 mm < required 20.0 mm")
    assert v.status == "infeasible" and not v.accepted and v.wrench_set_fits
    assert v.clearance is not None and v.clearance.min_distance == 0.01 and v.clearance.pair == ("l5", "support")
    ok = judge(chk, (), dict(cl, min_distance=0.05))
    assert ok.status == "feasible" and ok.state_problems == () and ok.clearance.min_distance == 0.05
    unknown = judge(chk, (), {"ran": False, "reason": "no collision geometry"})
    assert unknown.status == "feasible" and unknown.notes == ("clearance not checked: no collision geometry",)
    assert judge(chk, ()).clearance is None and judge(chk, ()).notes == ()
