"""Exact numbers of the stiffness analysis (wrenchplan/statics/stiffness.py, issue 27).

Every map of ``compute_stiffness_maps`` is compared entry by entry with an independent dense
solve of the linear equations of docs/method.md ("The stiffness analysis under the support
contact", thesis (3.14)-(3.32)) on random but fixed matrices: a generally unsymmetric ``Kbar``
(task and grip moments make ``K_geo`` unsymmetric), 3- and 6-row task wrenches, no support,
a 3-row point support and a bilateral 6-row grip. The singular / ill-conditioned branches of
``_solve`` are driven with hand-built matrices whose condition number is known exactly, and
the error each stage raises must name that stage, word for word: it is what the user reads.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from wrenchplan.errors import NumericalError
from wrenchplan.statics.stiffness import _solve, compute_stiffness_maps, effective_stiffness

KBAR = "Kbar"
CONTACT = "J_c Kbar^-1 J_c^T"
TASK = "J_e Kbar^-1 N_c J_e^T (task compliance)"
ACT = "S D S^T (actuation cannot reach every task direction)"


def _raises_exactly(what, check, call):
    """``call()`` raises NumericalError with exactly the message of ``_solve`` for ``what``:
    with ``check`` ``"<what> is singular (condition number <c>)"``, without it ``"<what> is
    singular"``."""
    with pytest.raises(NumericalError) as info:
        call()
    text = str(info.value)
    if check:
        assert re.fullmatch(re.escape(what) + r" is singular \(condition number [^()]+\)", text), text
    else:
        assert text == f"{what} is singular", text
    return text


# ----------------------------------------------------------------------------------------------
# effective stiffness (3.15)


def test_effective_stiffness_is_the_plain_sum_of_the_three_terms():
    """``Kbar = S_f K_f S_f^T + S_a K_a S_a^T + K_geo`` (3.15): each term enters with a plus
    sign, entry by entry (an unsymmetric K_geo, all three terms distinct and non-zero)."""
    rng = np.random.default_rng(3)
    K_f = np.diag([900.0, 0.0, 0.0, 700.0])
    K_a = np.diag([0.0, 300.0, 450.0, 0.0])
    K_a[1, 2] = K_a[2, 1] = 40.0
    K_geo = rng.normal(size=(4, 4)) * 25.0
    Kbar = effective_stiffness(K_f, K_a, K_geo)
    assert Kbar.shape == (4, 4)
    for i in range(4):
        for j in range(4):
            assert Kbar[i, j] == pytest.approx(K_f[i, j] + K_a[i, j] + K_geo[i, j], rel=1e-15, abs=1e-12)
    # a hand-checked entry: 900 + 0 + K_geo[0, 0]
    assert Kbar[0, 0] - K_geo[0, 0] == pytest.approx(900.0)
    assert Kbar[1, 2] - K_geo[1, 2] == pytest.approx(40.0)


# ----------------------------------------------------------------------------------------------
# the maps against an independent dense solve


def _case(seed, rows_e, rows_c, n=13, n_a=9):
    """Random but fixed inputs: ``Kbar`` positive definite plus an unsymmetric part, a full
    ``K_a``, actuated joints in a scrambled order, torque half ranges of different sizes."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    Kbar = A @ A.T + n * np.eye(n) + 0.8 * rng.normal(size=(n, n))  # unsymmetric like K_geo
    J_e = rng.normal(size=(rows_e, n))
    J_c = None if rows_c == 0 else rng.normal(size=(rows_c, n))
    act_idx = rng.permutation(n)[:n_a]
    L = rng.normal(size=(n_a, n_a))
    K_a = np.diag(rng.uniform(200.0, 800.0, n_a)) + 5.0 * L @ L.T
    tau_lim = rng.uniform(5.0, 90.0, n_a)
    return Kbar, J_e, act_idx, K_a, tau_lim, J_c


def _reference(Kbar, J_e, act_idx, K_a, tau_lim, J_c):
    """Every map from dense KKT solves of docs/method.md, one unit column at a time.

    * contact held, tool free: ``Kbar dq + J_c^T df_c = w``, ``J_c dq = 0`` gives
      ``dq = Kbar^-1 N_c w`` and ``N_c w = w - J_c^T df_c`` (3.18, 3.19);
    * contact and tool held at a tool displacement ``dx``: ``Kbar dq + J_c^T df_c + J_e^T df_e
      = 0``, ``J_c dq = 0``, ``J_e dq = dx`` gives ``df_e = -K_e dx`` (3.28);
    * least ``D^-1``-weighted ``tau'`` with ``S tau' = y`` (3.30);
    * (3.14) with both held and the least-weighted ``tau'``: ``dq``, ``df_c``, ``tau'`` per
      unit ``df_e`` and ``dtau_a = -K_a dq_a + tau'`` (3.11).
    """
    n = Kbar.shape[0]
    n_e = J_e.shape[0]
    n_a = len(act_idx)
    n_c = 0 if J_c is None else J_c.shape[0]
    Jc = np.zeros((0, n)) if J_c is None else J_c
    S_a = np.zeros((n, n_a))
    for k, j in enumerate(act_idx):
        S_a[j, k] = 1.0
    D_inv = np.diag([1.0 / t for t in tau_lim])

    # contact held, tool free: compliance C = Kbar^-1 N_c and N_c column by column
    M = np.zeros((n + n_c, n + n_c))
    M[:n, :n] = Kbar
    M[:n, n:] = Jc.T
    M[n:, :n] = Jc
    C = np.zeros((n, n))
    N_c = np.zeros((n, n))
    for k in range(n):
        w = np.zeros(n)
        w[k] = 1.0
        x = np.linalg.solve(M, np.concatenate([w, np.zeros(n_c)]))
        C[:, k] = x[:n]
        N_c[:, k] = w - Jc.T @ x[n:]
    Lam = J_e @ C @ J_e.T
    S = J_e @ C @ S_a

    # contact and tool held at a prescribed tool displacement: the tool's stiffness
    P = np.zeros((n + n_c + n_e, n + n_c + n_e))
    P[:n + n_c, :n + n_c] = M
    P[:n, n + n_c:] = J_e.T
    P[n + n_c:, :n] = J_e
    K_e = np.zeros((n_e, n_e))
    for k in range(n_e):
        rhs = np.zeros(n + n_c + n_e)
        rhs[n + n_c + k] = 1.0
        K_e[:, k] = -np.linalg.solve(P, rhs)[n + n_c:]

    # least D^-1-weighted tau' reaching a tool displacement y: min tau'^T D^-1 tau', S tau' = y
    Q = np.block([[2.0 * D_inv, S.T], [S, np.zeros((n_e, n_e))]])
    S_pinv = np.zeros((n_a, n_e))
    for k in range(n_e):
        rhs = np.zeros(n_a + n_e)
        rhs[n_a + k] = 1.0
        S_pinv[:, k] = np.linalg.solve(Q, rhs)[:n_a]

    # (3.14) with both held, unknowns x = (dq, df_c, tau'), least D^-1-weighted tau'
    nx = n + n_c + n_a
    Ceq = np.zeros((n + n_c + n_e, nx))
    Ceq[:n, :n] = Kbar
    Ceq[:n, n:n + n_c] = Jc.T
    Ceq[:n, n + n_c:] = -S_a
    Ceq[n:n + n_c, :n] = Jc
    Ceq[n + n_c:, :n] = J_e
    H = np.zeros((nx, nx))
    H[n + n_c:, n + n_c:] = 2.0 * D_inv
    m = Ceq.shape[0]
    KKT = np.block([[H, Ceq.T], [Ceq, np.zeros((m, m))]])
    B_q = np.zeros((n, n_e))
    B_c = np.zeros((n_c, n_e))
    T = np.zeros((n_a, n_e))
    for k in range(n_e):
        df_e = np.zeros(n_e)
        df_e[k] = 1.0
        r = np.zeros(m)
        r[:n] = -J_e.T @ df_e
        sol = np.linalg.solve(KKT, np.concatenate([np.zeros(nx), r]))
        B_q[:, k] = sol[:n]
        B_c[:, k] = sol[n:n + n_c]
        T[:, k] = sol[n + n_c:nx]
    B_tau = T - K_a @ B_q[act_idx]
    return dict(N_c=N_c, Lambda=Lam, K_e=K_e, S=S, S_pinv=S_pinv, B_q=B_q, B_tau=B_tau,
                B_c=None if J_c is None else B_c, T=T)


def _same(actual, expected, rtol=1e-9):
    """Entry by entry, relative to the matrix's largest entry."""
    assert actual.shape == expected.shape, (actual.shape, expected.shape)
    scale = max(np.abs(expected).max(), 1e-300)
    err = np.abs(actual - expected).max()
    assert err <= rtol * scale, f"max error {err:.3g} vs scale {scale:.3g}"


CASES = [(rows_e, rows_c, seed) for rows_e in (3, 6) for rows_c in (0, 3, 6) for seed in (1, 2)]


@pytest.mark.parametrize("rows_e, rows_c, seed", CASES)
def test_every_map_equals_the_dense_kkt_solve(rows_e, rows_c, seed):
    """Kbar, N_c (3.19), Lambda, K_e = Lambda^-1 (3.28), S, S^+ (3.30), B_q, B_tau (3.20) and
    B_c (3.23) equal the independent dense solves of ``_reference``, entry by entry, for 3- and
    6-row task wrenches with no support, a 3-row support and a bilateral 6-row support."""
    Kbar, J_e, act_idx, K_a, tau_lim, J_c = _case(100 * rows_e + 10 * rows_c + seed, rows_e, rows_c)
    assert np.abs(Kbar - Kbar.T).max() > 0.1 * np.abs(Kbar).max() / Kbar.shape[0]
    ref = _reference(Kbar, J_e, act_idx, K_a, tau_lim, J_c)
    maps = compute_stiffness_maps(Kbar, J_e, act_idx, K_a, tau_lim, J_c)
    np.testing.assert_array_equal(maps.Kbar, Kbar)
    for name in ("N_c", "Lambda", "K_e", "S", "S_pinv", "B_q", "B_tau"):
        _same(getattr(maps, name), ref[name])
    if J_c is None:
        assert maps.B_c is None
        np.testing.assert_array_equal(maps.N_c, np.eye(Kbar.shape[0]))
    else:
        _same(maps.B_c, ref["B_c"])
    # the torque the feedback adds is S^+ Lambda df_e (3.32 without its uncertainty term)
    _same(maps.S_pinv @ maps.Lambda, ref["T"])
    # the same maps without the condition test (as inside the optimisers)
    quiet = compute_stiffness_maps(Kbar, J_e, act_idx, K_a, tau_lim, J_c, check=False)
    for name in ("N_c", "Lambda", "K_e", "S", "S_pinv", "B_q", "B_tau"):
        np.testing.assert_array_equal(getattr(quiet, name), getattr(maps, name))


def test_a_hand_sized_case_with_contact():
    """Three joints, ``Kbar = diag(2, 4, 5)``, the support holds joint 0, the task row moves
    joints 1 and 2 equally, joints 1 and 2 are actuated: by hand ``N_c = diag(0, 1, 1)``,
    ``Lambda = 1/4 + 1/5 = 0.45``, ``S = [1/4, 1/5]``; with ``D = diag(1, 3)``
    ``S^+ = D S^T / (S D S^T) = [1/4, 3/5] / 0.1825``; ``tau' = S^+ Lambda df_e``,
    ``dq = Kbar^-1 (S_a tau' - J_e^T df_e)`` and ``B_c`` is the support's share of it."""
    Kbar = np.diag([2.0, 4.0, 5.0])
    J_e = np.array([[0.0, 1.0, 1.0]])
    J_c = np.array([[1.0, 0.0, 0.0]])
    act_idx = np.array([1, 2])
    K_a = np.diag([10.0, 20.0])
    tau_lim = np.array([1.0, 3.0])
    maps = compute_stiffness_maps(Kbar, J_e, act_idx, K_a, tau_lim, J_c)
    np.testing.assert_allclose(maps.N_c, np.diag([0.0, 1.0, 1.0]), atol=1e-15)
    np.testing.assert_allclose(maps.Lambda, [[0.45]], rtol=1e-14)
    np.testing.assert_allclose(maps.K_e, [[1.0 / 0.45]], rtol=1e-14)
    np.testing.assert_allclose(maps.S, [[0.25, 0.2]], rtol=1e-14)
    sds = 0.25 * 0.25 * 1.0 + 0.2 * 0.2 * 3.0
    np.testing.assert_allclose(maps.S_pinv, [[0.25 / sds], [0.6 / sds]], rtol=1e-14)
    tau_p = np.array([0.25 / sds, 0.6 / sds]) * 0.45
    dq = np.array([0.0, (tau_p[0] - 1.0) / 4.0, (tau_p[1] - 1.0) / 5.0])
    assert dq[1] + dq[2] == pytest.approx(0.0, abs=1e-15)  # the tool holds
    np.testing.assert_allclose(maps.B_q[:, 0], dq, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(maps.B_tau[:, 0], tau_p - np.array([10.0 * dq[1], 20.0 * dq[2]]), rtol=1e-13)
    np.testing.assert_allclose(maps.B_c, [[0.0]], atol=1e-15)


# ----------------------------------------------------------------------------------------------
# _solve: the three ways to fail, with their exact messages


def test_solve_returns_the_solution_of_a_well_conditioned_system():
    """``_solve(A, B) = A^-1 B`` for an invertible A (checked by multiplying back)."""
    A = np.array([[4.0, 1.0], [2.0, 3.0]])
    B = np.array([[1.0, 0.0, 2.0], [0.0, 1.0, -1.0]])
    X = _solve(A, B, "A")
    np.testing.assert_allclose(A @ X, B, atol=1e-14)
    np.testing.assert_allclose(X[:, 0], [0.3, -0.2], rtol=1e-14)


def test_solve_checks_the_condition_number_by_default():
    """With the default ``check`` a condition number above 1e13 raises, though the matrix is
    invertible (cond(diag(1, 1e-14)) = 1e14, finite); ``check=False`` solves it."""
    A = np.diag([1.0, 1e-14])
    assert np.isfinite(np.linalg.cond(A)) and np.linalg.cond(A) > 1e13
    text = _raises_exactly("A", True, lambda: _solve(A, np.eye(2), "A"))
    assert text == "A is singular (condition number 1e+14)"
    _raises_exactly("A", True, lambda: _solve(A, np.eye(2), "A", True))
    np.testing.assert_allclose(_solve(A, np.eye(2), "A", check=False), np.diag([1.0, 1e14]), rtol=1e-15)


def test_solve_condition_threshold_is_strictly_above_1e13():
    """The limit is ``cond > 1e13``: cond exactly 1e13 passes, 1e13 + 0.5 (representable) raises."""
    at = np.diag([1e13, 1.0])
    assert np.linalg.cond(at) == 1e13
    np.testing.assert_allclose(_solve(at, np.eye(2), "A"), np.diag([1e-13, 1.0]), rtol=1e-15)
    above = np.diag([1e13 + 0.5, 1.0])
    assert 1e13 < np.linalg.cond(above) <= 1e13 + 1.0
    _raises_exactly("A", True, lambda: _solve(above, np.eye(2), "A"))


def test_solve_infinite_condition_number_raises_with_the_name():
    """An exactly singular matrix (cond = inf) raises before the solve, naming ``what``."""
    text = _raises_exactly("Foo", True, lambda: _solve(np.zeros((2, 2)), np.eye(2), "Foo"))
    assert text == "Foo is singular (condition number inf)"


def test_solve_without_check_lapack_singular_raises_with_the_name():
    """``check=False``: LAPACK's singular-matrix error becomes ``"<what> is singular"``."""
    _raises_exactly("Foo bar", False, lambda: _solve(np.zeros((2, 2)), np.eye(2), "Foo bar", check=False))


def test_solve_without_check_non_finite_solution_raises_with_the_name():
    """``check=False``: a pivot so small that ``A^-1 B`` overflows (1e10 / 1e-300 = inf, and
    diag(1, 1e-320) gives nan) is singular too, ``"<what> is singular"``."""
    _raises_exactly("Foo", False, lambda: _solve(np.array([[1e-300]]), np.array([[1e10]]), "Foo", check=False))
    _raises_exactly("Bar", False, lambda: _solve(np.diag([1.0, 1e-320]), np.eye(2), "Bar", check=False))


# ----------------------------------------------------------------------------------------------
# compute_stiffness_maps: every stage's failure names that stage, check on and off


def _soft_kbar():
    """``Kbar = diag(1, 1, 1e-14)`` (cond 1e14, invertible); joint 2 neither in the task nor
    actuated, so every later matrix is the identity: only the Kbar test can fail."""
    return dict(Kbar=np.diag([1.0, 1.0, 1e-14]), J_e=np.array([[1.0, 0.0, 0.0]]), act_idx=np.array([0]),
                K_a=np.eye(1), tau_lim=np.ones(1))


def test_ill_conditioned_kbar_raises_by_default_and_passes_without_check():
    """cond(Kbar) = 1e14 > 1e13: the default ``check`` (and ``check=True``) raises
    ``"Kbar is singular (condition number 1e+14)"``; ``check=False`` returns the maps, with
    ``Lambda = K_e = 1``."""
    a = _soft_kbar()
    args = (a["Kbar"], a["J_e"], a["act_idx"], a["K_a"], a["tau_lim"])
    text = _raises_exactly(KBAR, True, lambda: compute_stiffness_maps(*args))
    assert text == "Kbar is singular (condition number 1e+14)"
    _raises_exactly(KBAR, True, lambda: compute_stiffness_maps(*args, None, True))
    maps = compute_stiffness_maps(*args, None, check=False)
    np.testing.assert_allclose(maps.Lambda, [[1.0]], rtol=1e-15)
    np.testing.assert_allclose(maps.K_e, [[1.0]], rtol=1e-15)
    np.testing.assert_allclose(maps.S_pinv, [[1.0]], rtol=1e-15)


def test_singular_kbar_messages_with_and_without_check():
    """A zero Kbar: ``"Kbar is singular (condition number inf)"`` with check, ``"Kbar is
    singular"`` without (LAPACK's error), with and without a support."""
    a = _soft_kbar()
    J_c = np.array([[0.0, 1.0, 0.0]])
    for jc in (None, J_c):
        args = (np.zeros((3, 3)), a["J_e"], a["act_idx"], a["K_a"], a["tau_lim"], jc)
        assert _raises_exactly(KBAR, True, lambda: compute_stiffness_maps(*args)).endswith("(condition number inf)")
        _raises_exactly(KBAR, False, lambda: compute_stiffness_maps(*args, check=False))


def _soft_contact():
    """``Kbar = I``, support rows ``e_0`` and ``1e-7 e_1``: ``J_c Kbar^-1 J_c^T = diag(1, 1e-14)``
    (cond 1e14, invertible) while ``N_c = diag(0, 0, 1)`` exactly; the task and the actuator sit
    on joint 2, so nothing else is ill-conditioned."""
    return dict(Kbar=np.eye(3), J_e=np.array([[0.0, 0.0, 1.0]]), act_idx=np.array([2]), K_a=np.eye(1),
                tau_lim=np.ones(1), J_c=np.array([[1.0, 0.0, 0.0], [0.0, 1e-7, 0.0]]))


def test_ill_conditioned_contact_matrix_raises_with_check_only():
    """cond(J_c Kbar^-1 J_c^T) = 1e14: ``check=True`` raises ``"J_c Kbar^-1 J_c^T is singular
    (condition number 1e+14)"``; ``check=False`` returns ``N_c = diag(0, 0, 1)`` (3.19)."""
    a = _soft_contact()
    args = (a["Kbar"], a["J_e"], a["act_idx"], a["K_a"], a["tau_lim"], a["J_c"])
    text = _raises_exactly(CONTACT, True, lambda: compute_stiffness_maps(*args, check=True))
    assert text == "J_c Kbar^-1 J_c^T is singular (condition number 1e+14)"
    maps = compute_stiffness_maps(*args, check=False)
    np.testing.assert_allclose(maps.N_c, np.diag([0.0, 0.0, 1.0]), atol=1e-9)
    np.testing.assert_allclose(maps.Lambda, [[1.0]], rtol=1e-12)
    np.testing.assert_allclose(maps.B_c, [[0.0], [0.0]], atol=1e-9)


def test_singular_contact_matrix_messages_with_and_without_check():
    """Two identical support rows: ``J_c Kbar^-1 J_c^T`` is exactly singular; the message names
    it with check and without."""
    a = _soft_contact()
    J_c = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    args = (a["Kbar"], a["J_e"], a["act_idx"], a["K_a"], a["tau_lim"], J_c)
    _raises_exactly(CONTACT, True, lambda: compute_stiffness_maps(*args, check=True))
    _raises_exactly(CONTACT, False, lambda: compute_stiffness_maps(*args, check=False))


def _soft_task():
    """``Kbar = I``, no support, task rows ``[1, 0, 1e7]`` and ``[0, 1, 0]`` with joints 0, 1
    actuated (``D = I``): ``Lambda = diag(1 + 1e14, 1)`` (cond about 1e14, invertible) while
    ``S D S^T = I``: only the task compliance is ill-conditioned."""
    return dict(Kbar=np.eye(3), J_e=np.array([[1.0, 0.0, 1e7], [0.0, 1.0, 0.0]]), act_idx=np.array([0, 1]),
                K_a=np.eye(2), tau_lim=np.ones(2))


def test_ill_conditioned_task_compliance_raises_with_check_only():
    """cond(Lambda) ~ 1e14: ``check=True`` raises the task-compliance message; ``check=False``
    returns ``K_e = Lambda^-1 = diag(1 / (1 + 1e14), 1)`` (3.28) and ``S^+ = I``."""
    a = _soft_task()
    args = (a["Kbar"], a["J_e"], a["act_idx"], a["K_a"], a["tau_lim"], None)
    _raises_exactly(TASK, True, lambda: compute_stiffness_maps(*args, check=True))
    maps = compute_stiffness_maps(*args, check=False)
    np.testing.assert_allclose(maps.Lambda, np.diag([1.0 + 1e14, 1.0]), rtol=1e-15)
    np.testing.assert_allclose(maps.K_e, np.diag([1.0 / (1.0 + 1e14), 1.0]), rtol=1e-14)
    np.testing.assert_allclose(maps.S_pinv, np.eye(2), rtol=1e-15)


def test_singular_task_compliance_messages_with_and_without_check():
    """A zero task Jacobian: ``Lambda = 0``; the message names the task compliance, with check
    and without, with and without a support."""
    a = _soft_task()
    for jc in (None, np.array([[0.0, 0.0, 1.0]])):
        args = (a["Kbar"], np.zeros((2, 3)), a["act_idx"], a["K_a"], a["tau_lim"], jc)
        _raises_exactly(TASK, True, lambda: compute_stiffness_maps(*args, check=True))
        _raises_exactly(TASK, False, lambda: compute_stiffness_maps(*args, check=False))


def _soft_actuation():
    """``Kbar = I``, no support, task rows ``[1, 0, 0]`` and ``[0, 1e-7, 1]`` with joints 0, 1
    actuated: ``Lambda = diag(1, 1 + 1e-14)`` is well conditioned but ``S = diag(1, 1e-7)`` and
    ``S D S^T = diag(1, 1e-14)`` (cond 1e14, invertible)."""
    return dict(Kbar=np.eye(3), J_e=np.array([[1.0, 0.0, 0.0], [0.0, 1e-7, 1.0]]), act_idx=np.array([0, 1]),
                K_a=np.eye(2), tau_lim=np.ones(2))


def test_ill_conditioned_actuation_raises_with_check_only():
    """cond(S D S^T) = 1e14: ``check=True`` raises the actuation message; ``check=False``
    returns ``S^+ = D S^T (S D S^T)^-1 = diag(1, 1e7)`` (3.30)."""
    a = _soft_actuation()
    args = (a["Kbar"], a["J_e"], a["act_idx"], a["K_a"], a["tau_lim"], None)
    text = _raises_exactly(ACT, True, lambda: compute_stiffness_maps(*args, check=True))
    assert text.startswith("S D S^T (actuation cannot reach every task direction) is singular (condition number 1")
    maps = compute_stiffness_maps(*args, check=False)
    np.testing.assert_allclose(maps.S, np.diag([1.0, 1e-7]), rtol=1e-15)
    np.testing.assert_allclose(maps.S_pinv, np.diag([1.0, 1e7]), rtol=1e-12)


def test_unreachable_task_direction_messages_with_and_without_check():
    """The only actuated joint does not move the task row: ``S = 0``, ``S D S^T`` exactly
    singular while ``Lambda = 1``; the message says the actuation cannot reach every task
    direction, with check and without."""
    args = (np.eye(2), np.array([[1.0, 0.0]]), np.array([1]), np.eye(1), np.ones(1), None)
    text = _raises_exactly(ACT, True, lambda: compute_stiffness_maps(*args, check=True))
    assert text == "S D S^T (actuation cannot reach every task direction) is singular (condition number inf)"
    _raises_exactly(ACT, False, lambda: compute_stiffness_maps(*args, check=False))
