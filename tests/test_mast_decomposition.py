"""Passive decomposition (thesis eqs. 2.5-2.13) checked against finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.mast.decomposition import (coriolis_matrix, decompose, jacobian_time_variation,
                                           shape_coriolis)
from wrenchplan.mast.robot import MastRobot, default_robot_path

EPS = 1e-6


@pytest.fixture(scope="module")
def robot():
    return MastRobot(read_robot_spec(default_robot_path()))


@pytest.fixture(scope="module")
def state(robot):
    rng = np.random.default_rng(3)
    q = robot.static_equilibrium(robot.configuration(stage=(0.2, 0.1)))
    q[robot.mast] += rng.normal(scale=2e-3, size=12)
    q[robot.arms] += rng.normal(scale=0.3, size=14)
    v = rng.normal(scale=0.5, size=robot.nv)
    v[robot.mast] *= 0.05
    return q, v


def _S(robot, q):
    return decompose(robot, q).S


def test_decomposed_inertia_block_diagonal(robot, state):
    q, _ = state
    dec = decompose(robot, q)
    S = dec.S
    Mbar = S.T @ dec.M @ S
    n = robot.nv
    assert np.abs(Mbar[: n - 2, n - 2:]).max() < 1e-9 * np.abs(Mbar).max()
    np.testing.assert_allclose(Mbar[n - 2:, n - 2:], dec.Lambda, rtol=1e-9)
    np.testing.assert_allclose(dec.Delta_top.T @ dec.Delta_top, np.eye(n - 2), atol=1e-12)
    np.testing.assert_allclose(dec.J_h @ dec.Delta_top, 0, atol=1e-12)
    np.testing.assert_allclose(dec.J_h @ dec.Delta_perp, np.eye(2), atol=1e-12)
    # eq. 2.12: the arm columns of Delta_top are the identity
    arm_cols = dec.Delta_top[np.ix_(robot.arms, np.arange(12, n - 2))]
    np.testing.assert_allclose(arm_cols, np.eye(14))


def test_nu_E_is_d_x_s_dt(robot, state):
    q, v = state
    dec = decompose(robot, q)
    nu_L, nu_E = dec.velocities(v)
    np.testing.assert_allclose(dec.S @ np.concatenate([nu_L, nu_E]), v, atol=1e-10)
    x = lambda s: robot.x_s(pin.integrate(robot.model, q, s * v))
    np.testing.assert_allclose(nu_E, (x(EPS) - x(-EPS)) / (2 * EPS), atol=1e-8)


def test_each_subsystem_passive(robot, state):
    """Mbar_dot - 2 Cbar skew per block with Cbar = S^T (M Sdot + C S) (eq. 2.9)."""
    q, v = state
    m = robot.model
    qp, qm = pin.integrate(m, q, EPS * v), pin.integrate(m, q, -EPS * v)
    S = _S(robot, q)
    Sdot = (_S(robot, qp) - _S(robot, qm)) / (2 * EPS)
    Mbar = lambda x: _S(robot, x).T @ robot.mass_matrix(x) @ _S(robot, x)
    Mbar_dot = (Mbar(qp) - Mbar(qm)) / (2 * EPS)
    M, C = robot.mass_matrix(q), coriolis_matrix(robot, q, v)
    Cbar = S.T @ (M @ Sdot + C @ S)
    n = robot.nv
    L, E = slice(0, n - 2), slice(n - 2, n)
    scale = np.abs(Cbar).max()
    for blk in (L, E):
        N = Mbar_dot[blk, blk] - 2 * Cbar[blk, blk]
        assert np.abs(N + N.T).max() < 1e-5 * scale
    assert np.abs(Mbar_dot[L, E]).max() < 1e-5 * scale         # decoupled inertia stays decoupled
    np.testing.assert_allclose(Cbar[L, E], -Cbar[E, L].T, atol=1e-5 * scale)

    # the closed forms used by the stage controller agree with the finite-difference Cbar
    dec = decompose(robot, q, M)
    C_E, bias = shape_coriolis(dec.Lambda, dec.Delta_perp, C, jacobian_time_variation(robot, q, v), v)
    np.testing.assert_allclose(C_E, Cbar[E, E], atol=1e-5 * scale)
    nu = np.linalg.solve(S, v)
    np.testing.assert_allclose(bias, Cbar[E] @ nu, atol=1e-5 * scale * np.abs(nu).max())
