"""Compliant contact models of the simulation: the support contact and the task wall.

Forces are those applied **by the robot on the environment** (METHOD.md), world frame, at
the frame origin; the environment pushes back on the robot with the opposite force.

* :class:`SpringContact` — a stiff 3D spring-damper ``f = K (p - a) + B v`` anchored at ``a``:
  the bilateral support hold (thesis 3.5) and the task wall holding the tool.
* :class:`FrictionContact` — the frictional support (thesis 3.6): a unilateral normal
  spring-damper ``f_n = max(0, k_n d_n + b_n v_n)`` (zero when separated, ``d_n <= 0``) and
  a tangential *stick anchor*: ``f_t = k_t (p_t - a_t) + b_t v_t`` while
  ``|f_t| <= mu f_n``; beyond that the contact slides: ``f_t = mu f_n f_t/|f_t|`` and the
  anchor is moved so that the spring alone carries it, ``a_t = p_t - f_t / k_t``. The
  regularisation of Coulomb's law is the finite stick stiffness ``k_t``: a sticking contact
  deflects by at most ``mu f_n / k_t`` before it slides. The anchor travel is the slip.

Both are *pre-loaded*: anchored so that the nominal force ``f*`` is produced at the nominal
point ``p*`` (``a = p* - K^-1 f*``), i.e. the nominal state is at rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ContactParams:
    """Stiffness and damping of a compliant contact.

    Attributes:
        stiffness: ``k`` [N/m] (normal and tangential alike).
        damping: ``b`` [N s/m].
    """

    stiffness: float = 5.0e4
    damping: float = 500.0

    def compliance(self) -> np.ndarray:
        """``K^-1`` ``(3, 3)`` [m/N] of a sticking contact."""
        return np.eye(3) / self.stiffness


class SpringContact:
    """Bilateral 3D spring-damper anchored at ``anchor`` [m]."""

    kind = "bilateral"

    def __init__(self, params: ContactParams, anchor: np.ndarray) -> None:
        self.k, self.b = float(params.stiffness), float(params.damping)
        self.anchor = np.array(anchor, dtype=float)
        self.slip = 0.0
        self.slipping = False
        self.in_contact = True

    @classmethod
    def preloaded(cls, params: ContactParams, p0: np.ndarray, f0: np.ndarray) -> "SpringContact":
        """Anchored so that ``f0`` [N] is produced at ``p0`` [m] at rest."""
        return cls(params, np.asarray(p0, float) - np.asarray(f0, float)[:3] / params.stiffness)

    def force(self, p: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Force by the robot on the environment [N] at position ``p`` [m], velocity ``v`` [m/s]."""
        return self.k * (p - self.anchor) + self.b * v

    def friction_ratio(self, f: np.ndarray) -> float:
        return 0.0


class FrictionContact:
    """Unilateral normal spring-damper plus a Coulomb stick/slip tangential anchor.

    Args:
        params: stiffness [N/m] and damping [N s/m] (normal and tangential).
        normal: inward unit normal ``n_c`` (robot -> surface).
        mu: friction coefficient [-].
        anchor: surface point (normal direction) and stick point (tangential) [m].
    """

    kind = "friction"

    def __init__(self, params: ContactParams, normal: np.ndarray, mu: float, anchor: np.ndarray) -> None:
        self.k, self.b = float(params.stiffness), float(params.damping)
        self.n = np.asarray(normal, float) / np.linalg.norm(normal)
        self.mu = float(mu)
        self.anchor = np.array(anchor, dtype=float)
        self.slip = 0.0          # anchor travel while in contact [m]
        self.slipping = False    # sliding at the last evaluation
        self.in_contact = True   # f_n > 0 at the last evaluation

    @classmethod
    def preloaded(cls, params: ContactParams, normal, mu, p0, f0) -> "FrictionContact":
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

    def friction_ratio(self, f: np.ndarray) -> float:
        """``|f_t| / (mu f_n)`` (inf when ``f_n <= 0``)."""
        fn = f @ self.n
        ft = np.linalg.norm(f - fn * self.n)
        return float(ft / (self.mu * fn)) if fn > 0.0 else float("inf")
