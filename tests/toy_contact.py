"""A toy contact kind for the tests (a bilateral box on the normal component only): registered
in a test through ``monkeypatch``, it shows that a new kind needs one module and a registry line."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Tuple

import numpy as np

from wrenchplan.contacts import ContactModel


@dataclass(frozen=True)
class NormalBand(ContactModel):
    """Toy kind: ``lo <= f_c . n_c <= hi``, tangential forces free."""

    lo: float = 0.0
    hi: float = 0.0
    type: ClassVar[str] = "normal_band"
    keys: ClassVar[Tuple[str, ...]] = ("type", "rows", "normal", "lo", "hi")

    @classmethod
    def from_section(cls, sec, rows, normal):
        return cls(rows, normal, lo=sec.number("lo"), hi=sec.number("hi"))

    def names(self):
        return ("f_n upper", "f_n lower")

    def slacks(self, f_c, margin=0.0):
        fn = np.atleast_2d(f_c)[:, :3] @ self.normal
        return np.stack([self.hi - margin - fn, fn - self.lo - margin], axis=1)

    def slack_gradient_norms(self, B_c):
        g = np.linalg.norm(B_c[:3].T @ self.normal)
        return np.array([g, g])

    def halfspaces(self, margin=0.0):
        return np.vstack([self.normal, -self.normal]), np.array([self.hi - margin, -self.lo - margin])

    @property
    def force_scale(self):
        return max(abs(self.hi), abs(self.lo), 1.0)

    def describe(self):
        return f"normal band [{self.lo}, {self.hi}] N"
