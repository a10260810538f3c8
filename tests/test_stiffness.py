"""Stiffness maps (wrenchplan/statics/stiffness.py) against a direct solve of the KKT system of
docs/method.md: unknowns (dq, df_c, tau'), equations
Kbar dq + J_c^T df_c - S_a tau' = -J_e^T df_e, J_c dq = 0, J_e dq = 0, least D^-1-weighted tau'."""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.errors import NumericalError
from wrenchplan.statics.stiffness import compute_stiffness_maps, effective_stiffness

from conftest import random_q


def kkt_solve(Kbar, J_e, act_idx, tau_lim, df_e, J_c=None):
    """``(dq, df_c, tau')`` minimising ``tau'^T D^-1 tau'`` under the linearised equilibrium and
    the held contacts, by one dense solve of the stacked KKT matrix."""
    n = Kbar.shape[0]
    n_a = len(act_idx)
    n_e = J_e.shape[0]
    n_c = 0 if J_c is None else J_c.shape[0]
    Sa = np.zeros((n, n_a))
    Sa[act_idx, np.arange(n_a)] = 1.0
    nx = n + n_c + n_a
    # equality constraints C x = r
    rows = [np.hstack([Kbar] + ([J_c.T] if n_c else []) + [-Sa])]
    rhs = [-J_e.T @ df_e]
    if n_c:
        rows.append(np.hstack([J_c, np.zeros((n_c, n_c + n_a))]))
        rhs.append(np.zeros(n_c))
    rows.append(np.hstack([J_e, np.zeros((n_e, n_c + n_a))]))
    rhs.append(np.zeros(n_e))
    C = np.vstack(rows)
    r = np.concatenate(rhs)
    Hs = np.zeros((nx, nx))
    Hs[n + n_c:, n + n_c:] = np.diag(2.0 / tau_lim)
    m = C.shape[0]
    KKT = np.block([[Hs, C.T], [C, np.zeros((m, m))]])
    sol = np.linalg.solve(KKT, np.concatenate([np.zeros(nx), r]))
    dq = sol[:n]
    df_c = sol[n:n + n_c] if n_c else None
    tau_p = sol[n + n_c:nx]
    return dq, df_c, tau_p


def _state(model, seed, rows_c, rows_e, full_K_a=False):
    rng = np.random.default_rng(seed)
    q = random_q(model, rng)
    f_c = rng.normal(size=rows_c) * 20.0 / np.sqrt(rows_c)
    f_e = rng.normal(size=rows_e) * 20.0 / np.sqrt(rows_e)
    if rows_c == 6:
        f_c[3:] *= 0.25
    if rows_e == 6:
        f_e[3:] *= 0.25
    K_a = np.diag(rng.uniform(200.0, 800.0, model.n_a))
    if full_K_a:
        L = rng.normal(size=(model.n_a, model.n_a)) * 20.0
        K_a = K_a + L @ L.T
    K_geo = model.geometric_stiffness(q, f_c, f_e)
    Kbar = effective_stiffness(model.K_f_full(), model.embed_actuated(K_a), K_geo.total)
    J_c = model.jacobian(q, model.support_frame, rows_c)
    J_e = model.jacobian(q, model.task_frame, rows_e)
    return rng, q, K_a, Kbar, J_c, J_e


def _close(actual, expected, rtol=1e-8):
    scale = max(np.abs(expected).max(), 1e-12)
    assert np.abs(actual - expected).max() <= rtol * scale, (
        f"max error {np.abs(actual - expected).max():.3g} vs scale {scale:.3g}"
    )


CASES = [(s, r) for s in (21, 22, 23) for r in (3, 6)]


@pytest.mark.parametrize("seed,rows", CASES)
def test_maps_match_direct_kkt_solve(dual_panda, seed, rows):
    m = dual_panda
    rng, q, K_a, Kbar, J_c, J_e = _state(m, seed, rows, rows)
    maps = compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, m.tau_lim, J_c)
    assert maps.B_tau.shape == (m.n_a, rows) and maps.B_c.shape == (rows, rows)
    for _ in range(5):
        df_e = rng.normal(size=rows) * 10.0
        dq, df_c, tau_p = kkt_solve(Kbar, J_e, m.act_idx, m.tau_lim, df_e, J_c)
        dtau_a = -K_a @ dq[m.act_idx] + tau_p
        _close(maps.B_tau @ df_e, dtau_a)
        _close(maps.B_c @ df_e, df_c)
        _close(maps.B_q @ df_e, dq)
        _close(maps.S_pinv @ maps.Lambda @ df_e, tau_p)
    np.testing.assert_allclose(maps.K_e @ maps.Lambda, np.eye(rows), atol=1e-9)


@pytest.mark.parametrize("seed,rows", CASES)
def test_maps_without_contact_match_kkt_without_contact_rows(dual_panda, seed, rows):
    m = dual_panda
    rng, q, K_a, Kbar, _, J_e = _state(m, seed, 3, rows)
    maps = compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, m.tau_lim, None)
    assert maps.B_c is None
    np.testing.assert_allclose(maps.N_c, np.eye(m.nv), atol=0)
    for _ in range(5):
        df_e = rng.normal(size=rows) * 10.0
        dq, _, tau_p = kkt_solve(Kbar, J_e, m.act_idx, m.tau_lim, df_e, None)
        _close(maps.B_tau @ df_e, -K_a @ dq[m.act_idx] + tau_p)
        _close(maps.B_q @ df_e, dq)
    np.testing.assert_allclose(maps.K_e @ maps.Lambda, np.eye(rows), atol=1e-9)


def test_maps_with_full_K_a_and_mixed_rows(dual_panda):
    """A non-diagonal K_a, 6-row grip contact with a 3-row task (and the reverse)."""
    m = dual_panda
    for rows_c, rows_e in ((6, 3), (3, 6)):
        rng, q, K_a, Kbar, J_c, J_e = _state(m, 31, rows_c, rows_e, full_K_a=True)
        maps = compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, m.tau_lim, J_c)
        for _ in range(3):
            df_e = rng.normal(size=rows_e) * 10.0
            dq, df_c, tau_p = kkt_solve(Kbar, J_e, m.act_idx, m.tau_lim, df_e, J_c)
            _close(maps.B_tau @ df_e, -K_a @ dq[m.act_idx] + tau_p)
            _close(maps.B_c @ df_e, df_c)


def test_held_contacts_and_projector_identities(dual_panda):
    m = dual_panda
    _, q, K_a, Kbar, J_c, J_e = _state(m, 41, 3, 3)
    maps = compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, m.tau_lim, J_c)
    # both contacts held: dq is in the null space of J_c and J_e
    assert np.abs(J_c @ maps.B_q).max() < 1e-10 * np.abs(maps.B_q).max() + 1e-14
    assert np.abs(J_e @ maps.B_q).max() < 1e-10 * np.abs(maps.B_q).max() + 1e-14
    # N_c is a projector that annihilates J_c Kbar^-1 from the right: J_c Kbar^-1 N_c = 0
    Kinv = np.linalg.inv(Kbar)
    assert np.abs(J_c @ Kinv @ maps.N_c).max() < 1e-10
    np.testing.assert_allclose(maps.N_c @ maps.N_c, maps.N_c, atol=1e-9)
    # S S^+ = I
    np.testing.assert_allclose(maps.S @ maps.S_pinv, np.eye(3), atol=1e-9)


def test_singular_Kbar_raises(dual_panda):
    m = dual_panda
    _, q, K_a, _, J_c, J_e = _state(m, 51, 3, 3)
    with pytest.raises(NumericalError, match="Kbar"):
        compute_stiffness_maps(np.zeros((m.nv, m.nv)), J_e, m.act_idx, K_a, m.tau_lim, J_c)
    # rank-deficient (one zero row/column) is singular too
    K = np.eye(m.nv) * 500.0
    K[5, 5] = 0.0
    with pytest.raises(NumericalError):
        compute_stiffness_maps(K, J_e, m.act_idx, K_a, m.tau_lim, J_c)


def test_degenerate_jacobians_raise(dual_panda):
    m = dual_panda
    _, q, K_a, Kbar, J_c, J_e = _state(m, 52, 3, 3)
    with pytest.raises(NumericalError):  # two identical contact rows: J_c Kbar^-1 J_c^T singular
        compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, m.tau_lim, np.vstack([J_c[:2], J_c[1]]))
    with pytest.raises(NumericalError):  # no task Jacobian at all
        compute_stiffness_maps(Kbar, np.zeros_like(J_e), m.act_idx, K_a, m.tau_lim, J_c)


@pytest.mark.parametrize("rows_c, rows_e", [(3, 6), (6, 6), (6, 3)])
def test_explicit_formulas_with_an_unsymmetric_Kbar(dual_panda, rows_c, rows_e):
    """With task or grip moments K_geo, hence Kbar, is not symmetric: every map equals its
    formula with the inverses written out (3.19, 3.28, 3.30), so a transposed ``Kbar^-1``
    (the same matrix only for a symmetric Kbar) is caught."""
    m = dual_panda
    _, q, K_a, Kbar, J_c, J_e = _state(m, 61, rows_c, rows_e)
    asym = np.abs(Kbar - Kbar.T).max() / np.abs(Kbar).max()
    assert asym > 1e-4, asym
    maps = compute_stiffness_maps(Kbar, J_e, m.act_idx, K_a, m.tau_lim, J_c)
    Ki = np.linalg.inv(Kbar)
    N_c = np.eye(m.nv) - J_c.T @ np.linalg.inv(J_c @ Ki @ J_c.T) @ J_c @ Ki
    Lam = J_e @ Ki @ N_c @ J_e.T
    S = (J_e @ Ki @ N_c)[:, m.act_idx]
    D = np.diag(m.tau_lim)
    _close(maps.N_c, N_c)
    _close(maps.Lambda, Lam)
    _close(maps.K_e, np.linalg.inv(Lam))
    _close(maps.S, S)
    _close(maps.S_pinv, D @ S.T @ np.linalg.inv(S @ D @ S.T))
    # with task moments the transposed inverse gives another projector and compliance at this
    # state, by far more than the tolerance; with a 6-row grip and a 3-row task the asymmetry
    # sits in the support arm, whose joints the grip holds: there the two projectors agree
    N_t = np.eye(m.nv) - J_c.T @ np.linalg.inv(J_c @ Ki.T @ J_c.T) @ J_c @ Ki.T
    Lam_t = J_e @ Ki.T @ N_t @ J_e.T
    moved = max(np.abs(N_t - N_c).max() / np.abs(N_c).max(), np.abs(Lam_t - Lam).max() / np.abs(Lam).max())
    assert (moved > 1e-6) == (rows_e == 6), moved
