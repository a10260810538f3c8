"""Frictionless unilateral contact: the hand may only push, ``f_c . n_c >= 0``, with no
tangential force (``f_c`` parallel to ``n_c``; e.g. a roller or a greased pad).

The third contact kind, added as one module plus its line in :data:`wrenchplan.contacts.KINDS`.
A 3-row point contact: the tangential components are constrained to zero by two pairs
of slacks with the tolerance ``tangential_tol`` [N] (a polytope: exact).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Tuple

import numpy as np

from .base import ContactModel, tangent_basis
from .friction import FRICTION_FORCE_SCALE, START_PRELOAD


@dataclass(frozen=True)
class UnilateralContact(ContactModel):
    """``f_n = f_c . n_c >= margin``, ``|f_c . t_i| <= tangential_tol`` (a thin slab around the normal ray)."""

    tangential_tol: float = 1.0

    type: ClassVar[str] = "unilateral"
    keys: ClassVar[Tuple[str, ...]] = ("type", "rows", "normal", "tangential_tol")

    @classmethod
    def from_section(cls, sec, rows: int, normal: np.ndarray) -> "UnilateralContact":
        if rows != 3:
            raise sec.error("rows", "a unilateral contact is a point contact: rows must be 3")
        return cls(3, normal, tangential_tol=sec.number("tangential_tol", 1.0, positive=True))

    def _rows(self) -> np.ndarray:
        T = tangent_basis(self.normal)
        return np.vstack([-self.normal, T[0], -T[0], T[1], -T[1]])

    def tangential_bound(self, fn: np.ndarray) -> np.ndarray:
        return np.where(np.asarray(fn, dtype=float) >= 0, self.tangential_tol, 0.0)

    def tangential_bound_label(self) -> str:
        return "tangential_tol"

    def names(self) -> Tuple[str, ...]:
        return ("f_c normal >= 0", "f_c[t1] upper", "f_c[t1] lower", "f_c[t2] upper", "f_c[t2] lower")

    def units(self) -> Tuple[str, ...]:
        return ("N",) * 5

    def slacks(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        A, b = self.halfspaces(margin)
        return b - np.atleast_2d(f_c)[:, :3] @ A.T

    def slack_gradient_norms(self, B_c: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self._rows() @ B_c[:3], axis=1)

    def halfspaces(self, margin: float = 0.0):
        return self._rows(), np.array([-margin] + [self.tangential_tol] * 4)

    @property
    def force_scale(self) -> float:
        return FRICTION_FORCE_SCALE

    def preload(self, f_c: np.ndarray, margin: float) -> np.ndarray:
        fn = float(np.asarray(f_c)[:3] @ self.normal)
        return max(fn, margin + START_PRELOAD) * np.asarray(self.normal, dtype=float)

    def describe(self) -> str:
        return f"frictionless unilateral contact (push only, tangential |f_t| <= {self.tangential_tol:g} N)"

    def record(self) -> dict:
        out = super().record()
        out["tangential_tol"] = self.tangential_tol
        return out
