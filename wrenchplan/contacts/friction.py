"""Frictional point contact (thesis 3.6): the cone ``|f_t| <= mu f_c . n_c``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Tuple

import numpy as np

from .base import ContactModel, tangent_basis

#: force scale of a friction contact in the optimisers [N] (a typical support force)
FRICTION_FORCE_SCALE = 50.0
#: extra preload of the IK/optimiser start along ``n_c`` beyond the contact margin [N]
START_PRELOAD = 5.0


@dataclass(frozen=True)
class FrictionContact(ContactModel):
    """A hand pushing on a surface with Coulomb friction.

    Attributes:
        mu: friction coefficient [-].
        pyramid_facets: facets of the inscribed pyramid used for meshes and volumes.
    """

    mu: float = 0.0
    pyramid_facets: int = 8

    type: ClassVar[str] = "friction"
    keys: ClassVar[Tuple[str, ...]] = ("type", "rows", "mu", "normal", "pyramid_facets")
    polytope_is_exact: ClassVar[bool] = False

    @classmethod
    def from_section(cls, sec, rows: int, normal: np.ndarray) -> "FrictionContact":
        if rows != 3:
            raise sec.error("rows", "a friction contact is a point contact: rows must be 3")
        mu = sec.number("mu", positive=True)
        facets = sec.number("pyramid_facets", 8, integer=True, low=3)
        return cls(3, normal, mu=mu, pyramid_facets=facets)

    def tangential_bound(self, fn: np.ndarray) -> np.ndarray:
        return self.mu * np.asarray(fn, dtype=float)

    def slack_scales(self, f_c0: np.ndarray) -> np.ndarray:
        return np.array([max(self.mu * float(np.linalg.norm(f_c0)), 1.0)])

    def names(self) -> Tuple[str, ...]:
        return ("friction cone",)

    def units(self) -> Tuple[str, ...]:
        return ("N",)

    def slacks(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """``mu (f_c . n_c) - |f_c - (f_c . n_c) n_c| - margin`` (exact cone)."""
        f_c = np.atleast_2d(f_c)
        n = self.normal
        fn = f_c[:, :3] @ n
        ft = np.linalg.norm(f_c[:, :3] - np.outer(fn, n), axis=1)
        return (self.mu * fn - ft - margin)[:, None]

    def slack_gradient_norms(self, B_c: np.ndarray) -> np.ndarray:
        n = self.normal
        P = np.eye(3) - np.outer(n, n)
        return np.array([self.mu * np.linalg.norm(B_c[:3].T @ n) + np.linalg.norm(P @ B_c[:3], 2)])

    def halfspaces(self, margin: float = 0.0):
        """The *inscribed* pyramid with ``pyramid_facets`` facets (inner, i.e. safe)."""
        n = self.normal
        T = tangent_basis(n)
        k = self.pyramid_facets
        angles = 2.0 * np.pi * (np.arange(k) + 0.5) / k
        U = np.cos(angles)[:, None] * T[0] + np.sin(angles)[:, None] * T[1]
        # edge of the inscribed k-gon at apothem mu cos(pi/k) f_n
        return U - self.mu * np.cos(np.pi / k) * n, np.full(k, -margin)

    def config_inequalities(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        fn = f_c[:3] @ self.normal
        ft = np.linalg.norm(f_c[:3] - fn * self.normal)
        return np.array([(ft - self.mu * fn + margin) / self.force_scale])

    @property
    def force_scale(self) -> float:
        return FRICTION_FORCE_SCALE

    def preload(self, f_c: np.ndarray, margin: float) -> np.ndarray:
        """At least ``margin + START_PRELOAD`` along ``n_c``."""
        f_c = np.array(f_c, dtype=float)
        fn = f_c[:3] @ self.normal
        need = margin + START_PRELOAD
        if fn < need:
            f_c[:3] += (need - fn) * self.normal
        return f_c

    def tangential_bound_label(self) -> str:
        return "mu f_n"

    def simulated(self, params, p0: np.ndarray, R0: np.ndarray, f0: np.ndarray):
        """A :class:`~wrenchplan.sim.springs.CoulombSpring` (unilateral normal spring, stick/slip anchor)."""
        if self.rows != 3:
            return super().simulated(params, p0, R0, f0)
        from ..sim.springs import CoulombSpring

        return CoulombSpring.preloaded(params, self.normal, self.mu, p0, f0)

    def simulated_description(self) -> str:
        return f"unilateral normal spring-damper + tangential stick anchor, Coulomb mu = {self.mu:g}"

    def describe(self) -> str:
        return f"frictional point contact, mu = {self.mu:g}"

    def record(self) -> dict:
        out = super().record()
        out["mu"] = self.mu
        return out

    def mesh_note(self) -> str:
        return f"inscribed pyramid, {self.pyramid_facets} facets"
