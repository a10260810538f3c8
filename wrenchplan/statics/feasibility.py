"""Vertex-by-vertex inclusion check ``W_e^d (+) B_eps in W_e`` (thesis 3.22, 3.25, 3.26).

Because ``tau_a`` and ``f_c`` are affine in ``f_e`` and every constraint set is convex,
checking the vertices of ``W_e^d`` is exact. Every (vertex, constraint) pair gets a slack in
the constraint's own unit (``N m`` for torques, ``N`` for contact forces); the plan is
feasible when every slack is >= 0. The friction cone is checked exactly, not as a pyramid.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
from typing import List, Optional

import numpy as np

from ..arrays import readonly
from ..contacts.base import ContactModel
from .response import TorqueBox, VertexResponse
from ..spec.task_spec import Margins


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
        for name in ("vertices", "tau_a", "f_c", "slacks"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    @property
    def fits(self) -> bool:
        """Every slack >= 0: ``W_e^d (+) B_eps`` lies in ``W_e``. Only one part of the verdict
        (:mod:`wrenchplan.verdict` also weighs the state's own problems)."""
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


@functools.lru_cache(maxsize=64)
def _torque_columns(names: tuple, units: tuple):
    """Names, units and kinds of the ``2 n_a`` torque columns (upper, lower per joint)."""
    cols = tuple(f"tau[{n}] {side}" for n in names for side in ("upper", "lower"))
    return cols, tuple(u for u in units for _ in (0, 1)), ("torque",) * len(cols)


def check_response(
    vertices: np.ndarray,
    response: VertexResponse,
    box: TorqueBox,
    margins: Margins = Margins(),
    contact: Optional[ContactModel] = None,
) -> FeasibilityCheck:
    """Slack of every vertex of ``W_e^d`` against ``W_e^tau`` and ``W_e^c`` (with margins).

    Torque slack ``tau_max - m - tau_i(v) - eps |B_tau,i|`` and the mirrored lower one; the
    ``eps`` term is the ball ``B_eps`` of (3.22): the worst point of ``v + B_eps``. The
    contact slacks are the contact model's (exact), minus ``eps`` times their gradient
    bound (3.25). ``contact`` is used when the response has a contact part.
    """
    V = np.atleast_2d(np.asarray(vertices, dtype=float))
    use_c = contact is not None and response.with_contact
    slacks = vertex_slacks(V - response.f_e0, response.tau_a0, response.B_tau, response.f_c0 if use_c else None,
                           response.B_c, box, margins, contact if use_c else None)
    names, units, kinds = _torque_columns(box.names, box.units)
    f_c = None
    if use_c:
        f_c = response.f_c(V)
        names = names + tuple(contact.names())
        units = units + tuple(contact.units())
        kinds = kinds + ("contact",) * (slacks.shape[1] - len(kinds))
    return FeasibilityCheck(V, response.tau_a(V), f_c, slacks, names, units, kinds)


def vertex_slacks(dF: np.ndarray, tau_a0: np.ndarray, B_tau: np.ndarray, f_c0, B_c, box: TorqueBox,
                  margins, contact) -> np.ndarray:
    """The slacks of :func:`~wrenchplan.statics.feasibility.check_response` (3.22/3.25), ``(N, m)``, the
    same numbers without its bookkeeping (names, read-only copies): ``dF`` are the vertices
    minus ``f_e*``; ``contact``/``f_c0`` ``None`` for no contact."""
    eps = margins.wrench_ball
    tau = tau_a0 + dF @ B_tau.T
    g_tau = eps * np.linalg.norm(B_tau, axis=1)
    n_a = len(tau_a0)
    n_cs = 0 if contact is None or f_c0 is None else len(contact.names())
    out = np.empty((len(dF), 2 * n_a + n_cs))
    out[:, 0:2 * n_a:2] = box.tau_max - margins.torque - tau - g_tau
    out[:, 1:2 * n_a:2] = tau - (box.tau_min + margins.torque) - g_tau
    if n_cs:
        f_c = f_c0 + dF @ B_c.T
        out[:, 2 * n_a:] = contact.slacks(f_c, margins.contact) - eps * contact.slack_gradient_norms(B_c)
    return out
