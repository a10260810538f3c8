"""Compliant contact models of the simulation: the support contact and the task wall.

Wrenches are those applied **by the robot on the environment** (docs/method.md), world frame,
``[force; moment]`` at the frame origin; the environment pushes back with the opposite.

* :class:`PoseSpring` — a stiff spring-damper on the frame's pose, 3 rows (position) or
  6 rows (pose)::

      f = k (p - a) + b v                    [N]
      n = k_r log3(R R_a^T) + b_r omega      [N m]   (6 rows only)

  anchored at ``(a, R_a)``: the bilateral support hold (thesis 3.5; a 6-row grip on a bar),
  the task wall holding the tool (a 6-D wall for ``task.space: wrench``) and the mast's
  support hand of the force ramp (thesis 3.6.1(b)).
* :class:`CoulombSpring` — the frictional point support (thesis 3.6): a unilateral normal
  spring-damper ``f_n = max(0, k d_n + b v_n)`` (zero when separated, ``d_n <= 0``) and a
  tangential *stick anchor*: ``f_t = k (p_t - a_t) + b v_t`` while ``|f_t| <= mu f_n``;
  beyond that the contact slides: ``f_t = mu f_n f_t/|f_t|`` and the anchor moves so that
  the spring alone carries it, ``a_t = p_t - f_t / k``. The regularisation of Coulomb's law
  is the finite stick stiffness ``k``; the anchor travel is the slip.

Both are *pre-loaded* by ``preloaded``: anchored so that the nominal wrench ``w*`` is
produced at the nominal pose (``a = p* - f*/k``, ``R_a = exp3(n*/k_r)^T R*``), i.e. the
nominal state is at rest. Which one holds a planning contact kind is the kind's own answer
(``ContactModel.simulated`` in :mod:`wrenchplan.contacts`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pinocchio as pin

from ..errors import WrenchplanError


class SimulationUnsupported(WrenchplanError):
    """The plan has a feature the simulation does not model (the static check still runs)."""


@dataclass(frozen=True)
class ContactParams:
    """Stiffness and damping of a compliant contact.

    Attributes:
        stiffness: ``k`` [N/m] (normal and tangential alike).
        damping: ``b`` [N s/m].
        rotational_stiffness: ``k_r`` [N m/rad] (6-row contacts only).
        rotational_damping: ``b_r`` [N m s/rad] (6-row contacts only).
    """

    stiffness: float = 5.0e4
    damping: float = 500.0
    rotational_stiffness: float = 500.0
    rotational_damping: float = 5.0

    def compliance(self, rows: int = 3) -> np.ndarray:
        """``K^-1`` ``(rows, rows)`` [m/N], [rad/(N m)] of a sticking contact."""
        c = [1.0 / self.stiffness] * 3 + [1.0 / self.rotational_stiffness] * (rows - 3)
        return np.diag(c)


class PoseSpring:
    """Bilateral spring-damper on a position (3 rows) or a pose (6 rows).

    Args:
        params: stiffnesses and dampings. anchor: ``a`` [m].
        rows: 3 or 6. R_anchor: ``R_a`` (6 rows; default identity).
    """

    slip = 0.0
    slipping = False
    in_contact = True

    def __init__(self, params: ContactParams, anchor: np.ndarray, rows: int = 3,
                 R_anchor: Optional[np.ndarray] = None) -> None:
        self.k, self.b = float(params.stiffness), float(params.damping)
        self.k_r, self.b_r = float(params.rotational_stiffness), float(params.rotational_damping)
        self.rows = int(rows)
        self.anchor = np.array(anchor, dtype=float)
        self.R_anchor = np.eye(3) if R_anchor is None else np.array(R_anchor, dtype=float)

    @classmethod
    def preloaded(cls, params: ContactParams, p0: np.ndarray, f0: np.ndarray,
                  R0: Optional[np.ndarray] = None) -> "PoseSpring":
        """Anchored so that ``f0`` (``(3,)`` [N] or ``(6,)`` [N; N m]) is produced at ``(p0, R0)`` at rest."""
        f0 = np.asarray(f0, dtype=float)
        anchor = np.asarray(p0, float) - f0[:3] / params.stiffness
        if len(f0) == 3:
            return cls(params, anchor)
        R0 = np.eye(3) if R0 is None else np.asarray(R0, float)
        R_a = pin.exp3(f0[3:] / params.rotational_stiffness).T @ R0
        return cls(params, anchor, 6, R_a)

    def force(self, p: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Force by the robot on the environment [N] at position ``p`` [m], velocity ``v`` [m/s]."""
        return self.k * (p - self.anchor) + self.b * v

    def wrench(self, oM: pin.SE3, v6: np.ndarray) -> np.ndarray:
        """``(rows,)`` wrench by the robot [N; N m] at pose ``oM``, world-aligned velocity ``v6``
        ``[v; omega]`` [m/s; rad/s]."""
        f = self.force(oM.translation, v6[:3])
        if self.rows == 3:
            return f
        n = self.k_r * pin.log3(oM.rotation @ self.R_anchor.T) + self.b_r * v6[3:]
        return np.concatenate([f, n])

    def friction_ratio(self, f: np.ndarray) -> float:
        return 0.0


class CoulombSpring:
    """Unilateral normal spring-damper plus a Coulomb stick/slip tangential anchor (3 rows).

    Args:
        params: stiffness [N/m] and damping [N s/m] (normal and tangential).
        normal: inward unit normal ``n_c`` (robot -> surface).
        mu: friction coefficient [-].
        anchor: surface point (normal direction) and stick point (tangential) [m].
    """

    rows = 3

    def __init__(self, params: ContactParams, normal: np.ndarray, mu: float, anchor: np.ndarray) -> None:
        self.k, self.b = float(params.stiffness), float(params.damping)
        self.n = np.asarray(normal, float) / np.linalg.norm(normal)
        self.mu = float(mu)
        self.anchor = np.array(anchor, dtype=float)
        self.slip = 0.0          # anchor travel while in contact [m]
        self.slipping = False    # sliding at the last evaluation
        self.in_contact = True   # f_n > 0 at the last evaluation

    @classmethod
    def preloaded(cls, params: ContactParams, normal, mu, p0, f0) -> "CoulombSpring":
        return cls(params, normal, mu, np.asarray(p0, float) - np.asarray(f0, float)[:3] / params.stiffness)

    def force(self, p: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Force by the hand on the surface [N]; updates the stick anchor and the slip."""
        n = self.n
        d = p - self.anchor
        dn, vn = d @ n, v @ n
        fn = self.k * dn + self.b * vn if dn > 0.0 else 0.0
        fn = max(fn, 0.0)
        dt, vt = d - dn * n, v - vn * n
        ft = self.k * dt + self.b * vt
        limit = self.mu * fn
        norm = float(np.sqrt(ft @ ft))
        over = norm > limit
        self.in_contact = fn > 0.0
        self.slipping = over and self.in_contact
        if over:  # slide (or, separated, follow the hand): the spring alone carries f_t
            ft = ft * (limit / norm)
            new = p - dn * n - ft / self.k  # on the surface plane: (p - dn n) . n = a . n
            if self.in_contact:
                self.slip += float(np.linalg.norm(new - self.anchor))
            self.anchor = new
        return fn * n + ft

    def wrench(self, oM: pin.SE3, v6: np.ndarray) -> np.ndarray:
        return self.force(oM.translation, v6[:3])

    def friction_ratio(self, f: np.ndarray) -> float:
        """``|f_t| / (mu f_n)`` (inf when ``f_n <= 0``)."""
        fn = f @ self.n
        ft = np.linalg.norm(f - fn * self.n)
        return float(ft / (self.mu * fn)) if fn > 0.0 else float("inf")
