"""Mast estimation (thesis eqs. 2.22-2.26): IMU maps, estimators, sensor placement."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np
import pytest

from wrenchplan.errors import InputError
from wrenchplan.mast.estimation import (
    METHODS, build_estimator, error_covariance, place_imus, stack_sensors,
)
from wrenchplan.mast.modes import compute_pod

ROOT = Path(__file__).resolve().parents[1]


def _chain(n_seg=5, seed=0, decay=0.45, noise=1e-4):
    """A synthetic mast: n_seg segments, 2 joints each; IMU k sees the summed tilts of
    joints 1..k (x and y); the end position is the lever-weighted sum; POD prior."""
    rng = np.random.default_rng(seed)
    n_f = 2 * n_seg
    H_list = []
    for k in range(n_seg):
        Hk = np.zeros((2, n_f))
        Hk[0, 0:2 * (k + 1):2] = 1.0
        Hk[1, 1:2 * (k + 1):2] = 1.0
        H_list.append(Hk)
    lever = 1.35 * np.arange(n_seg, 0, -1)
    S = np.zeros((2, n_f))
    S[0, 1::2], S[1, 0::2] = lever, -lever
    X = rng.normal(size=(400, n_f)) @ rng.normal(size=(n_f, n_f)) * (decay ** np.arange(n_f)) * 1e-3
    pod = compute_pod(X)
    noise_list = [noise**2 * np.eye(2) for _ in range(n_seg)]
    return pod, H_list, noise_list, S


def test_error_covariance_matches_monte_carlo():
    pod, H_list, noise, S = _chain()
    H, C_w = stack_sensors(H_list, noise, (1, 4))
    C = pod.covariance()
    rng = np.random.default_rng(5)
    N = 100_000
    q = rng.multivariate_normal(np.zeros(len(C)), C, size=N, method="cholesky")
    y = q @ H.T + rng.multivariate_normal(np.zeros(len(C_w)), C_w, size=N)
    for method in METHODS:
        est = build_estimator(pod.modes, C, H, C_w, S, 3, method)
        e = y @ est.L.T - q @ S.T
        np.testing.assert_allclose(e.T @ e / N, est.C_e, rtol=0.03, atol=1e-3 * np.abs(est.C_e).max())


def test_modal_map_equals_information_form_and_gaussian_conditioning():
    pod, H_list, noise, S = _chain()
    H, C_w = stack_sensors(H_list, noise, (0, 2, 3))
    U, s, r = np.array(pod.modes), np.array(pod.singular_values), 3
    y = np.random.default_rng(7).normal(size=H.shape[0]) * 1e-3
    est = build_estimator(U, pod.covariance(), H, C_w, S, r, "modal-map")
    # RESEARCH.md form: (A^T R^-1 A + Sigma_1^-1)^-1 A^T R^-1 y, A = H U_1, R = C_w + H U_2 Sigma_2 U_2^T H^T
    A = H @ U[:, :r]
    R = C_w + H @ U[:, r:] @ np.diag(s[r:]) @ U[:, r:].T @ H.T
    Ri = np.linalg.inv(R)
    xi = np.linalg.solve(A.T @ Ri @ A + np.diag(1.0 / s[:r]), A.T @ Ri @ y)
    np.testing.assert_allclose(est.estimate_state(y), U[:, :r] @ xi, rtol=1e-8, atol=1e-14)
    # all modes: the posterior mean of psi from the joint Gaussian of (psi, y)
    full = build_estimator(U, pod.covariance(), H, C_w, S, U.shape[0], "modal-map")
    C = pod.covariance()
    cov_psi_y, cov_yy = S @ C @ H.T, H @ C @ H.T + C_w
    np.testing.assert_allclose(full.estimate_output(y), cov_psi_y @ np.linalg.solve(cov_yy, y), rtol=1e-8)
    post = S @ C @ S.T - cov_psi_y @ np.linalg.solve(cov_yy, cov_psi_y.T)
    np.testing.assert_allclose(full.C_e, post, rtol=1e-7, atol=1e-20)


def test_thesis_map_equals_conditioning_of_psi_on_y_psi():
    pod, H_list, noise, S = _chain()
    H, C_w = stack_sensors(H_list, noise, (2, 4))
    C = pod.covariance()
    y = np.random.default_rng(8).normal(size=4) * 1e-3
    pinv = build_estimator(pod.modes, C, H, C_w, S, 4, "pinv")
    mapped = build_estimator(pod.modes, C, H, C_w, S, 4, "map")
    y_psi = pinv.estimate_output(y)                  # (2.25)
    C_e, C_psi = pinv.C_e, S @ C @ S.T               # y_psi ~ N(psi, C_e), psi ~ N(0, C_psi)
    # joint Gaussian of (psi, y_psi): cov = [[C_psi, C_psi], [C_psi, C_psi + C_e]]
    expected = C_psi @ np.linalg.solve(C_psi + C_e, y_psi)
    np.testing.assert_allclose(mapped.estimate_output(y), expected, rtol=1e-8)
    np.testing.assert_allclose(mapped.estimate_state(y), pinv.estimate_state(y))


@pytest.mark.parametrize("method", METHODS)
def test_noise_free_reconstruction_is_exact_when_modes_span_the_state(method):
    rng = np.random.default_rng(9)
    n_f, r = 10, 4
    U, _ = np.linalg.qr(rng.normal(size=(n_f, n_f)))
    sigma = np.r_[np.array([4.0, 2.0, 1.0, 0.5]) * 1e-6, np.zeros(n_f - r)]
    C = (U * sigma) @ U.T
    _, H_list, _, S = _chain(n_seg=5)
    H, _ = stack_sensors(H_list, [np.zeros((2, 2))] * 5, (1, 4))
    est = build_estimator(U, C, H, np.zeros((4, 4)), S, r, method)
    q = rng.normal(size=(20, r)) * 1e-3 @ U[:, :r].T        # true states in span(U_1)
    y = q @ H.T
    np.testing.assert_allclose(est.estimate_state(y), q, atol=1e-14)
    np.testing.assert_allclose(est.estimate_output(y), q @ S.T, atol=1e-13)
    assert est.cost == pytest.approx(0.0, abs=1e-20)


def test_exhaustive_placement_equals_brute_force_minimum():
    pod, H_list, noise, S = _chain(n_seg=5)
    C = pod.covariance()
    n_f = C.shape[0]

    def posterior_trace(seg):  # independent: tr S (C - C H^T (H C H^T + C_w)^-1 H C) S^T
        H = np.vstack([H_list[k] for k in seg])
        C_w = np.kron(np.eye(len(seg)), noise[0])
        G = C @ H.T @ np.linalg.inv(H @ C @ H.T + C_w)
        return np.trace(S @ (C - G @ H @ C) @ S.T)

    for n in (1, 2, 3):
        brute = {seg: posterior_trace(seg) for seg in combinations(range(5), n)}
        best = min(brute, key=brute.get)
        pl = place_imus(H_list, noise, n, pod.modes, C, S, n_f, "modal-map")
        assert pl.search == "exhaustive" and pl.evaluated == len(brute)
        assert pl.segments == best
        assert pl.cost == pytest.approx(brute[best], rel=1e-8)
        greedy = place_imus(H_list, noise, n, pod.modes, C, S, n_f, "modal-map", max_exhaustive=0)
        assert greedy.search == "greedy" and greedy.cost >= pl.cost * (1 - 1e-12)
        if n == 1:
            assert greedy.segments == best
    for method in ("pinv", "map"):     # the reduced estimators: brute force over their own C_e
        pl = place_imus(H_list, noise, 2, pod.modes, C, S, 4, method)
        costs = {}
        for seg in combinations(range(5), 2):
            H, C_w = stack_sensors(H_list, noise, seg)
            costs[seg] = np.trace(build_estimator(pod.modes, C, H, C_w, S, 4, method).C_e)
        assert pl.segments == min(costs, key=costs.get)
    with pytest.raises(InputError, match="IMUs"):
        place_imus(H_list, noise, 6, pod.modes, C, S, 4)
    with pytest.raises(InputError, match="estimator"):
        build_estimator(pod.modes, C, H_list[0], noise[0], S, 4, "kalman")


def test_error_covariance_formula_by_hand():
    # scalar: psi = q, y = q + w: L = 1/2 with var(q)=var(w)=1 gives (1/2-1)^2 + 1/4 = 1/2
    C_e = error_covariance(np.array([[0.5]]), np.eye(1), np.eye(1), np.eye(1), np.eye(1))
    assert C_e[0, 0] == pytest.approx(0.5)


@pytest.fixture(scope="module")
def mast():
    from wrenchplan.io.robot_file import read_robot_spec
    from wrenchplan.mast.robot import MAST_SEGMENT_FRAMES, MastRobot
    from wrenchplan.mast.imu import build_mast_sensing
    robot = MastRobot(read_robot_spec(ROOT / "robots" / "mast_iiwa.yaml"))
    sensing = build_mast_sensing(robot.model, robot.configuration(), robot.mast, MAST_SEGMENT_FRAMES[1:],
                                 "stage_base", 1e-4, 1e-3)
    return robot, sensing


def test_imu_and_output_maps_match_finite_differences(mast):
    from wrenchplan.mast.imu import measure_mast
    robot, sensing = mast
    n_f, segs, eps = len(robot.mast), tuple(range(6)), 1e-6
    rng = np.random.default_rng(3)
    q_f = rng.normal(size=n_f) * 1e-3
    dH, dS = np.zeros((12, n_f)), np.zeros((2, n_f))
    for j in range(n_f):
        d = np.zeros(n_f)
        d[j] = eps
        tp, _, pp = measure_mast(robot.model, sensing, q_f * 0 + d, np.zeros(n_f), segs)
        tm, _, pm = measure_mast(robot.model, sensing, q_f * 0 - d, np.zeros(n_f), segs)
        dH[:, j], dS[:, j] = (tp - tm)[0] / (2 * eps), (pp - pm)[0] / (2 * eps)
    np.testing.assert_allclose(dH, sensing.stacked(segs), atol=1e-6)
    np.testing.assert_allclose(dS, sensing.S, atol=1e-6)
    v_f = rng.normal(size=n_f) * 1e-2
    tilt, rate, psi = measure_mast(robot.model, sensing, q_f, v_f, segs)
    np.testing.assert_allclose(tilt[0], sensing.stacked(segs) @ q_f, atol=1e-5 * np.abs(q_f).sum())
    np.testing.assert_allclose(psi[0], sensing.psi0 + sensing.S @ q_f, atol=1e-4 * np.abs(q_f).sum())
    assert np.abs(rate[0] - sensing.stacked(segs) @ v_f).max() < 1e-2 * np.abs(v_f).max()
    # segment 1 sits above joint 1 only; segment 6 sees all x / y angles
    np.testing.assert_allclose(sensing.H[0][:, :2], np.eye(2), atol=1e-12)
    np.testing.assert_allclose(np.abs(sensing.H[5]).sum(axis=1), [6.0, 6.0], atol=1e-9)


def test_short_study_on_the_mast_robot(mast):
    from wrenchplan.mast.modes_study import ModesStudySpec, run_modes_study
    robot, _ = mast
    st = run_modes_study(robot, ModesStudySpec(duration=4.0, validation_duration=2.0, max_imus=3,
                                                  closed_loop_duration=2.0))
    assert st.pod.energy(2) <= st.pod.energy(4) <= 1.0 + 1e-12
    assert st.pod.n_samples == len(st.train.t) == st.pod_parts["open-loop"].n_samples + 201
    rms = [row.measured_rms["map"] for row in st.rows]
    assert rms[0] < st.psi_rms_motion            # the estimate beats the prior mean
    assert rms[-1] <= rms[0] * 1.05                # more IMUs do not make it worse
    q, v = st.observer.fill_state(robot.configuration(), np.zeros(robot.nv), np.zeros(4), np.zeros(4))
    assert q.shape == (robot.nv,) and np.all(np.isfinite(q[robot.mast]))
    np.testing.assert_allclose(q[robot.act], robot.configuration()[robot.act])
    # a controller run on the estimate: it sees encoder values for the arms and the IMU estimate of
    # the mast; with m = r (2 IMUs, 4 modes) and no noise the estimate reproduces the readings
    from dataclasses import replace
    from wrenchplan.mast.imu import ImuReader, ObservedController
    quiet = replace(st.sensing, tilt_std=0.0, rate_std=0.0)
    reader = ImuReader(robot.model, quiet, st.observer.segments)
    seen = []
    oc = ObservedController(lambda t, q, v, M, nle: seen.append((q, v, M)) or np.zeros(len(robot.act)),
                            robot.model, reader, st.observer)
    q_true = robot.static_equilibrium(robot.configuration())
    v_true = np.zeros(robot.nv)
    v_true[robot.mast] = 1e-3
    oc(0.0, q_true, v_true, None, None, True)
    qh, vh, Mh = seen[0]
    tilt, rate = reader.read(q_true, v_true)
    H = st.sensing.stacked(st.observer.segments)
    np.testing.assert_allclose(H @ qh[robot.mast], tilt, atol=1e-9)
    np.testing.assert_allclose(H @ vh[robot.mast], rate, atol=1e-9)
    np.testing.assert_array_equal(qh[robot.act], q_true[robot.act])
    np.testing.assert_allclose(Mh, robot.mass_matrix(qh), atol=1e-9)
    assert np.linalg.norm(robot.x_s(qh) - robot.x_s(q_true)) < 2e-3


def test_imu_low_pass_is_first_order(mast):
    from wrenchplan.mast.imu import ImuReader
    robot, sensing = mast
    raw = ImuReader(robot.model, sensing, (1, 4))
    lp = ImuReader(robot.model, sensing, (1, 4), cutoff_hz=40.0, dt=1e-3)
    q1, q2, v = robot.configuration(), robot.configuration(), np.zeros(robot.nv)
    q2[robot.mast] = 1e-3
    y1, y2 = raw.read(q1, v)[0], raw.read(q2, v)[0]
    np.testing.assert_allclose(lp.read(q1, v)[0], y1)
    alpha = 1 - np.exp(-2 * np.pi * 40.0 * 1e-3)
    np.testing.assert_allclose(lp.read(q2, v)[0], y1 + alpha * (y2 - y1), atol=1e-15)
    for _ in range(200):
        last = lp.read(q2, v)[0]
    np.testing.assert_allclose(last, y2, atol=1e-12)
    with pytest.raises(InputError, match="cut-off"):
        ImuReader(robot.model, sensing, (1,), cutoff_hz=0.0)
