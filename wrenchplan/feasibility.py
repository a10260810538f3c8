"""Vertex-by-vertex inclusion check ``W_e^d (+) B_eps in W_e`` (thesis 3.22, 3.25, 3.26).

Because ``tau_a`` and ``f_c`` are affine in ``f_e`` and every constraint set is convex,
checking the vertices of ``W_e^d`` is exact. Every (vertex, constraint) pair gets a slack in
the constraint's own unit (``N m`` for torques, ``N`` for contact forces); the plan is
feasible when every slack is >= 0. The friction cone is checked exactly, not as a pyramid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np

from .contact_set import contact_constraint_names, contact_slack_gradient_norms, contact_slacks
from .task_spec import ContactSpec, Margins


@dataclass(frozen=True)
class FeasibilityCheck:
    """Result of the inclusion check.

    Attributes:
        vertices: ``(N, n_e)`` absolute wrenches checked.
        tau_a: ``(N, n_a)`` predicted joint torques at each vertex [N m].
        f_c: ``(N, n_c)`` predicted contact wrench at each vertex [N], or ``None``.
        slacks: ``(N, m)`` slack of each (vertex, constraint), margins included.
        names: the ``m`` constraint names.
        units: the ``m`` units (``"N m"`` or ``"N"``).
        kinds: the ``m`` kinds (``"torque"`` or ``"contact"``).
    """

    vertices: np.ndarray
    tau_a: np.ndarray
    f_c: Optional[np.ndarray]
    slacks: np.ndarray
    names: tuple
    units: tuple
    kinds: tuple

    def __post_init__(self) -> None:
        for value in self.__dict__.values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)

    @property
    def feasible(self) -> bool:
        return bool(np.all(self.slacks >= 0.0))

    @property
    def min_slack(self) -> float:
        """Feasibility margin: the smallest slack (its unit is that of :attr:`binding`)."""
        return float(self.slacks.min())

    @property
    def binding(self) -> dict:
        """The (vertex, constraint) pair with the smallest slack."""
        i, j = np.unravel_index(int(np.argmin(self.slacks)), self.slacks.shape)
        return {"vertex": int(i), "constraint": self.names[j], "kind": self.kinds[j],
                "slack": float(self.slacks[i, j]), "unit": self.units[j]}

    def min_slack_by_kind(self) -> dict:
        out = {}
        for kind in sorted(set(self.kinds)):
            cols = [j for j, k in enumerate(self.kinds) if k == kind]
            out[kind] = float(self.slacks[:, cols].min())
        return out

    def violations(self) -> List[dict]:
        """Every (vertex, constraint) pair with negative slack, most violated first."""
        rows = []
        for i, j in zip(*np.nonzero(self.slacks < 0.0)):
            rows.append({"vertex": int(i), "constraint": self.names[j], "slack": float(self.slacks[i, j]), "unit": self.units[j]})
        return sorted(rows, key=lambda r: r["slack"])


def check_vertices(
    vertices: np.ndarray,
    nominal: np.ndarray,
    tau_a0: np.ndarray,
    B_tau: np.ndarray,
    tau_min: np.ndarray,
    tau_max: np.ndarray,
    joint_names: Sequence[str],
    margins: Margins = Margins(),
    f_c0: Optional[np.ndarray] = None,
    B_c: Optional[np.ndarray] = None,
    contact: Optional[ContactSpec] = None,
    torque_unit: Sequence[str] | None = None,
) -> FeasibilityCheck:
    """Slack of every vertex of ``W_e^d`` against ``W_e^tau`` and ``W_e^c`` (with margins).

    Torque slack ``tau_max - m - tau_i(v) - eps |B_tau,i|`` and the mirrored lower one; the
    ``eps`` term is the ball ``B_eps`` of (3.22): the worst point of ``v + B_eps``.
    """
    V = np.atleast_2d(np.asarray(vertices, dtype=float))
    dF = V - nominal
    tau = tau_a0 + dF @ B_tau.T
    eps = margins.wrench_ball
    g_tau = eps * np.linalg.norm(B_tau, axis=1)
    upper = tau_max - margins.torque - tau - g_tau
    lower = tau - (tau_min + margins.torque) - g_tau
    n_a = len(tau_a0)
    slacks = np.empty((len(V), 2 * n_a))
    slacks[:, 0::2], slacks[:, 1::2] = upper, lower
    names: List[str] = []
    for name in joint_names:
        names += [f"tau[{name}] upper", f"tau[{name}] lower"]
    units = []
    for k in range(n_a):
        u = "N m" if torque_unit is None else torque_unit[k]
        units += [u, u]
    kinds = ["torque"] * (2 * n_a)
    f_c = None
    if contact is not None:
        f_c = f_c0 + dF @ B_c.T
        cs = contact_slacks(f_c, contact, margins.contact) - eps * contact_slack_gradient_norms(B_c, contact)
        cnames = contact_constraint_names(contact)
        slacks = np.hstack([slacks, cs])
        names += cnames
        units += ["N m" if "[m" in c else "N" for c in cnames]
        kinds += ["contact"] * len(cnames)
    return FeasibilityCheck(V, tau, f_c, slacks, tuple(names), tuple(units), tuple(kinds))
