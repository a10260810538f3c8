"""Bilateral holding (thesis 3.5): the box ``|f_c,j| <= alpha`` (``alpha_moment`` for moments)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Tuple

import numpy as np

from .base import AXES6, ContactModel


@dataclass(frozen=True)
class BilateralContact(ContactModel):
    """A grip that can push and pull: every component within its bound.

    Attributes:
        alpha: force bound [N].
        alpha_moment: moment bound of a 6-row grip [N m].
    """

    alpha: float = 0.0
    alpha_moment: float = 0.0

    type: ClassVar[str] = "bilateral"
    keys: ClassVar[Tuple[str, ...]] = ("type", "rows", "alpha", "alpha_moment", "normal")
    needs_normal: ClassVar[bool] = False

    @classmethod
    def from_section(cls, sec, rows: int, normal: np.ndarray) -> "BilateralContact":
        alpha = sec.number("alpha", positive=True)
        alpha_m = sec.number("alpha_moment", positive=True) if rows == 6 else 0.0
        return cls(rows, normal, alpha=alpha, alpha_moment=alpha_m)

    def box_bounds(self) -> np.ndarray:
        return np.array([self.alpha] * 3 + [self.alpha_moment] * (self.rows - 3))

    def slack_scales(self, f_c0: np.ndarray) -> np.ndarray:
        return np.repeat(self.box_bounds(), 2)

    def names(self) -> Tuple[str, ...]:
        out = []
        for axis in AXES6[: self.rows]:
            out += [f"f_c[{axis}] upper", f"f_c[{axis}] lower"]
        return tuple(out)

    def units(self) -> Tuple[str, ...]:
        return tuple(u for k in range(self.rows) for u in (("N", "N") if k < 3 else ("N m", "N m")))

    def slacks(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """``alpha - margin -/+ f_c,j`` for each component, interleaved upper/lower."""
        f_c = np.atleast_2d(f_c)
        bound = self.box_bounds() - margin
        out = np.empty((len(f_c), 2 * self.rows))
        out[:, 0::2] = bound - f_c
        out[:, 1::2] = bound + f_c
        return out

    def slack_gradient_norms(self, B_c: np.ndarray) -> np.ndarray:
        return np.repeat(np.linalg.norm(B_c, axis=1), 2)

    def halfspaces(self, margin: float = 0.0):
        bound = self.box_bounds() - margin
        return np.vstack([np.eye(self.rows), -np.eye(self.rows)]), np.concatenate([bound, bound])

    def config_inequalities(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        bound = self.box_bounds() - margin
        return np.concatenate([f_c - bound, -f_c - bound]) / self.force_scale

    @property
    def force_scale(self) -> float:
        """``alpha`` [N]."""
        return self.alpha

    def simulated(self, params, p0: np.ndarray, R0: np.ndarray, f0: np.ndarray):
        """A bilateral :class:`~wrenchplan.sim.springs.PoseSpring` of the grip's rows (position or pose)."""
        from ..sim.springs import PoseSpring

        return PoseSpring.preloaded(params, p0, f0, R0)

    def simulated_description(self) -> str:
        return f"bilateral {'6-D pose' if self.rows == 6 else '3D'} spring-damper"

    def describe(self) -> str:
        extra = f", alpha_moment = {self.alpha_moment:g} N m" if self.rows == 6 else ""
        return f"bilateral holding, {self.rows} rows, alpha = {self.alpha:g} N{extra}"

    def record(self) -> dict:
        out = super().record()
        out["alpha"] = self.alpha
        if self.rows == 6:
            out["alpha_moment"] = self.alpha_moment
        return out
