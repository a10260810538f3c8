"""POD of mast snapshots (thesis eq. 2.3), the excitation simulation and `wrenchplan modes`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from wrenchplan.errors import InputError
from wrenchplan.mast.modes import compute_pod

ROOT = Path(__file__).resolve().parents[1]
MAST_SPEC = ROOT / "robots" / "mast_iiwa.yaml"


def _white(rng, n, k):
    """``(n, k)`` samples with zero mean and exactly identity covariance ``Z^T Z / n = I``."""
    Z = rng.normal(size=(n, k))
    Z -= Z.mean(axis=0)
    Q, _ = np.linalg.qr(Z)
    return np.sqrt(n) * Q


def _match_up_to_sign(A, B, tol):
    signs = np.sign(np.sum(A * B, axis=0))
    np.testing.assert_allclose(A * signs, B, atol=tol)


def test_pod_recovers_known_orthogonal_modes():
    rng = np.random.default_rng(1)
    n_f = 12
    U_true, _ = np.linalg.qr(rng.normal(size=(n_f, n_f)))
    sigma = 1e-4 * 0.5 ** np.arange(n_f)
    mean = rng.normal(size=n_f) * 1e-3
    X = mean + _white(rng, 400, n_f) * np.sqrt(sigma) @ U_true.T
    pod = compute_pod(X)
    np.testing.assert_allclose(pod.singular_values, sigma, rtol=1e-9)
    _match_up_to_sign(pod.modes, U_true, 1e-7)
    np.testing.assert_allclose(pod.mean, mean, atol=1e-15)
    np.testing.assert_allclose(pod.covariance(), np.cov(X.T, bias=True), atol=1e-16)
    xi = pod.coordinates(X)
    np.testing.assert_allclose(xi.T @ xi / len(X), np.diag(sigma), atol=1e-16)
    np.testing.assert_allclose(pod.reconstruct(xi), X, atol=1e-14)


def test_weighted_pod_recovers_mass_orthonormal_modes_of_a_spring_chain():
    # chain of 6 masses and springs: modes phi with K phi = w^2 M phi, phi^T M phi = I
    m = np.array([5.0, 4.0, 3.0, 2.5, 2.0, 1.0])
    k = np.array([900.0, 800.0, 700.0, 600.0, 500.0, 400.0])
    M = np.diag(m)
    K = np.diag(k + np.append(k[1:], 0.0)) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    w2, Phi = np.linalg.eig(np.linalg.solve(M, K))
    Phi = Phi[:, np.argsort(w2.real)].real
    Phi /= np.sqrt(np.einsum("ij,ij->j", Phi, M @ Phi))
    rng = np.random.default_rng(2)
    sigma = np.array([3.0, 1.0, 0.4, 0.1, 0.03, 0.01])
    X = _white(rng, 300, 6) * np.sqrt(sigma) @ Phi.T
    pod = compute_pod(X, weight=M)
    np.testing.assert_allclose(pod.singular_values, sigma, rtol=1e-9)
    _match_up_to_sign(pod.modes, Phi, 1e-7)
    np.testing.assert_allclose(pod.modes.T @ M @ pod.modes, np.eye(6), atol=1e-10)
    np.testing.assert_allclose(pod.coordinates(X)[:, :2] @ pod.modes[:, :2].T + pod.coordinates(X)[:, 2:]
                               @ pod.modes[:, 2:].T, X, atol=1e-12)
    plain = compute_pod(X)   # the unweighted POD finds orthonormal, i.e. different, modes
    assert np.abs(np.abs(plain.modes.T @ Phi) - np.eye(6)).max() > 0.05


def test_energy_fractions():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(50, 5)) * np.array([3.0, 2.0, 1.0, 0.5, 0.1])
    pod = compute_pod(X)
    e = pod.energy_fractions
    assert e.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.all(np.diff(e) <= 0) and np.all(e >= 0)
    assert pod.energy(2) == pytest.approx(pod.singular_values[:2].sum() / np.trace(np.cov(X.T, bias=True)))
    assert pod.energy(5) == pytest.approx(1.0)
    # the thesis's Table 2.1 values give its quoted ratios 0.943 / 0.987 the same way
    table = np.array([6.906e-5, 6.975e-6, 2.639e-6, 9.353e-7, 4.368e-7, 2.386e-7, 1.575e-7, 7.614e-8,
                      5.742e-8, 3.977e-8, 3.112e-8, 1.399e-8])
    Q, _ = np.linalg.qr(rng.normal(size=(12, 12)))
    pod_t = compute_pod(_white(rng, 100, 12) * np.sqrt(table) @ Q.T)
    assert pod_t.energy(2) == pytest.approx(0.943, abs=5e-4)
    assert pod_t.energy(4) == pytest.approx(0.987, abs=5e-4)


def test_equilibrium_reference_and_bad_input():
    X = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    pod = compute_pod(X, reference=np.zeros(2))
    np.testing.assert_allclose(pod.covariance(), X.T @ X / 3)
    with pytest.raises(InputError, match="NaN"):
        compute_pod(np.array([[np.nan, 0.0], [0.0, 1.0]]))
    with pytest.raises(InputError, match="shape"):
        compute_pod(np.zeros(4))
    with pytest.raises(InputError, match="positive definite"):
        compute_pod(X, weight=np.diag([1.0, -1.0]))


@pytest.fixture(scope="module")
def mast():
    from wrenchplan.io.robot_file import read_robot_spec
    from wrenchplan.mast.robot import MastRobot
    return MastRobot(read_robot_spec(MAST_SPEC))


def test_excitation_rests_without_input_and_is_deterministic(mast):
    from wrenchplan.mast.excitation import ExcitationSpec, simulate_excitation
    q0 = mast.static_equilibrium(mast.configuration())
    args = (mast.model, mast.mast, mast.act, mast.rm.spec.K_f, mast.rm.spec.B_f, q0)
    quiet = simulate_excitation(*args, ExcitationSpec(duration=0.5, settle=0.1, amplitude=0.0))
    assert np.abs(quiet.q - q0).max() < 1e-8 and np.abs(quiet.v).max() < 1e-6
    spec = ExcitationSpec(duration=1.0, settle=0.1, push_frames=("right_tool",), push_interval=0.2)
    a, b = simulate_excitation(*args, spec), simulate_excitation(*args, spec)
    np.testing.assert_array_equal(a.q, b.q)
    assert np.abs(a.q[:, mast.mast] - q0[mast.mast]).max() > 1e-6   # the mast moves
    assert np.all(np.isfinite(a.v))


def test_modes_cli_writes_outputs_and_rejects_bad_input(tmp_path):
    from wrenchplan.cli.modes import modes
    out = tmp_path / "modes"
    args = [str(MAST_SPEC), "--out", str(out), "--imus", "2", "--duration", "4", "--validation-duration", "2",
            "--closed-loop-duration", "2"]
    res = CliRunner().invoke(modes, args)
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["singular_values"]) == 12
    assert summary["energy"]["first_2"] <= summary["energy"]["first_4"] <= 1.0
    assert len(summary["placement"]["segments"]) == 2
    assert set(summary["energy_by_training_part"]) == {"open-loop", "closed-loop"}
    for name in ("modes.png", "singular_values.png", "estimate.png", "modes.nc"):
        assert (out / name).stat().st_size > 0
    res = CliRunner().invoke(modes, args)
    assert res.exit_code == 2 and "--overwrite" in res.output
    res = CliRunner().invoke(modes, [str(MAST_SPEC), "--out", str(tmp_path / "x"), "--imus", "9"])
    assert res.exit_code == 2 and "IMUs" in res.output
    assert not (tmp_path / "x").exists()
    res = CliRunner().invoke(modes, [str(ROOT / "robots" / "tiny.yaml"), "--out", str(tmp_path / "y")])
    assert res.exit_code == 2 and "Traceback" not in res.output
