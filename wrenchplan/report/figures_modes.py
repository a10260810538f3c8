"""Figures of `wrenchplan modes`: dominant mast modes (thesis Fig. 2.4), singular values
(Table 2.1) and the mast-end estimate against ground truth (Fig. 2.5); matplotlib Agg,
rendered to PNG bytes (:func:`modes_figures_png`) for :mod:`wrenchplan.io.modes_output`."""

from __future__ import annotations

import io
from typing import Dict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

THESIS_SIGMA = np.array([6.906e-5, 6.975e-6, 2.639e-6, 9.353e-7, 4.368e-7, 2.386e-7, 1.575e-7, 7.614e-8,
                         5.742e-8, 3.977e-8, 3.112e-8, 1.399e-8])   # Table 2.1 [rad^2]


def figure_modes(heights: np.ndarray, shapes: np.ndarray, base_height: float, energy: np.ndarray) -> plt.Figure:
    """One panel per mode: x and y deflection of the segment tops along the mast (unit mode)."""
    n = shapes.shape[0]
    fig, axes = plt.subplots(1, n, figsize=(2.6 * n, 4.2), sharey=True)
    axes = np.atleast_1d(axes)
    z = np.r_[base_height, heights]
    for k, ax in enumerate(axes):
        d = np.vstack([[0.0, 0.0], shapes[k]])
        scale = np.abs(d).max() or 1.0
        ax.plot(d[:, 0] / scale, z, "o-", color="#1f77b4", label="x")
        ax.plot(d[:, 1] / scale, z, "s--", color="#d62728", label="y")
        ax.axvline(0, color="0.6", lw=0.8)
        ax.set_xlim(-1.15, 1.15)
        ax.set_title(f"mode {k + 1} ({100 * energy[k]:.2f} %)", fontsize=9)
        ax.set_xlabel("deflection (normalised)")
    axes[0].set_ylabel("height [m]")
    axes[0].legend(fontsize=8, loc="lower right")
    fig.suptitle("dominant proper orthogonal modes of the mast (cf. thesis Fig. 2.4)", fontsize=10)
    fig.tight_layout()
    return fig


def figure_singular_values(sigma: np.ndarray, energy: np.ndarray) -> plt.Figure:
    """Singular values (ours and thesis Table 2.1) and cumulative energy."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
    i = np.arange(1, len(sigma) + 1)
    a.semilogy(i, np.maximum(sigma, 1e-30), "o-", label="this model (simulated)")
    a.semilogy(np.arange(1, 13), THESIS_SIGMA, "s--", color="0.5", label="thesis Table 2.1 (hardware)")
    a.set_xlabel("mode i")
    a.set_ylabel(r"$\sigma_i$ [rad$^2$]")
    a.legend(fontsize=8)
    b.plot(i, np.cumsum(energy), "o-", label="this model")
    b.plot(np.arange(1, 13), np.cumsum(THESIS_SIGMA) / THESIS_SIGMA.sum(), "s--", color="0.5", label="thesis")
    b.set_xlabel("number of modes r")
    b.set_ylabel(r"$\sum_{i\leq r}\sigma_i / \sum\sigma_i$")
    b.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_estimate(t: np.ndarray, psi_true: np.ndarray, psi_est: np.ndarray, n_imus: np.ndarray,
                    rms: dict, label: str) -> plt.Figure:
    """Mast-end x/y, true vs estimated, and RMS error against the number of IMUs (cf. Fig. 2.5)."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for j, ax in enumerate(axes[:2]):
        ax.plot(t, 1e3 * psi_true[:, j], color="k", lw=1.2, label="ground truth")
        ax.plot(t, 1e3 * psi_est[:, j], color="#ff7f0e", lw=0.9, label=label)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"mast end {'xy'[j]} [mm]")
    axes[0].legend(fontsize=8)
    ax = axes[2]
    for key, values in rms.items():
        ax.plot(n_imus, 1e3 * np.asarray(values), "o-", label=key)
    ax.axhline(2.82, color="0.5", ls=":", label="thesis, 2 IMUs (hardware)")
    ax.set_xlabel("number of IMUs")
    ax.set_ylabel("RMS error [mm]")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def modes_figures_png(run, dpi: int = 110) -> Dict[str, bytes]:
    """``{file name: PNG bytes}`` of a :class:`~wrenchplan.mast.modes_run.ModesRun`:
    ``modes.png``, ``singular_values.png``, ``estimate.png`` (each figure closed once drawn)."""
    st, heights, shapes = run.study, run.heights, run.shapes
    energy = np.asarray(st.pod.energy_fractions)
    base = float(heights[0] - (heights[1] - heights[0]))
    out = {}
    for name, draw in (
        ("modes.png", lambda: figure_modes(heights, shapes, base, energy)),
        ("singular_values.png", lambda: figure_singular_values(np.asarray(st.pod.singular_values), energy)),
        ("estimate.png", lambda: figure_estimate(
            st.validation.t, st.psi_true, st.psi_est, [r.n_imus for r in st.rows],
            {k: [r.measured_rms[k] for r in st.rows] for k in st.rows[0].measured_rms},
            f"{st.spec.method}, {st.spec.n_imus} IMUs")),
    ):
        fig = draw()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        plt.close(fig)
        out[name] = buf.getvalue()
    return out
