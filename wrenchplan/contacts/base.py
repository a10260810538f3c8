"""The contact model of the support hand: the contact wrench set ``W_c`` (thesis 3.5, 3.6).

One subclass per contact kind (:mod:`.bilateral`, :mod:`.friction`, :mod:`.unilateral`),
registered in :mod:`wrenchplan.contacts`; every other module asks the model, never the
kind's name. A kind provides: its task-file keys and parser, the exact slacks of the
inclusion check, the gradient bound of each slack (for the wrench ball of 3.25), a
polytope (``A f_c <= b``, an inner approximation where ``W_c`` is not a polytope), the
inequalities of the configuration problem (3.33), a force scale for the optimisers'
scaling, how to present itself (names, units, normal/tangential split, record), and the
compliant model that holds it in the closed-loop simulation (:meth:`ContactModel.simulated`).

Forces are applied by the support hand on the surface; ``normal`` is the inward normal
``n_c`` (robot -> surface), so a pushing contact has ``f_c . n_c >= 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Optional, Tuple

import numpy as np

from ..arrays import readonly

AXES6 = ("fx", "fy", "fz", "mx", "my", "mz")


def tangent_basis(n: np.ndarray) -> np.ndarray:
    """``(2, 3)`` orthonormal tangent directions ``t1, t2`` with ``t1 x t2 = n``."""
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    return np.vstack([t1, np.cross(n, t1)])


@dataclass(frozen=True)
class ContactModel:
    """Base of every contact kind.

    Attributes:
        rows: 3 (point force) or 6 (grip wrench ``[force; moment]``).
        normal: inward unit normal ``n_c`` (robot -> surface), world frame.
        type: the kind's name in task files (class attribute).
        keys: the task-file keys of ``contact:`` the kind reads (class attribute).
        polytope_is_exact: whether :meth:`halfspaces` is ``W_c`` itself (``False``: an
            inner approximation, used for meshes and volumes only; the check is exact).
        needs_normal: whether the set depends on ``n_c`` (a bar support must then give
            ``contact.normal``; class attribute).
    """

    rows: int
    normal: np.ndarray

    type: ClassVar[str] = ""
    keys: ClassVar[Tuple[str, ...]] = ()
    polytope_is_exact: ClassVar[bool] = True
    needs_normal: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "normal", readonly(self.normal))

    # ---------------------------------------------------------------- parsing
    @classmethod
    def from_section(cls, sec, rows: int, normal: np.ndarray) -> "ContactModel":
        """Build from the task file's ``contact:`` section (a :class:`wrenchplan.io.schema.Section`)."""
        raise NotImplementedError

    # ---------------------------------------------------------------- the set
    def names(self) -> Tuple[str, ...]:
        """Names of the constraints, in the column order of :meth:`slacks`."""
        raise NotImplementedError

    def units(self) -> Tuple[str, ...]:
        return tuple("N m" if "[m" in n else "N" for n in self.names())

    def slacks(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Exact slacks ``(N, m)`` of ``(N, rows)`` contact wrenches [N] ([N m] for moments)."""
        raise NotImplementedError

    def slack_gradient_norms(self, B_c: np.ndarray) -> np.ndarray:
        """Upper bound of ``|d slack_j / d f_e|`` for each constraint, ``(m,)`` (ball margin 3.25)."""
        raise NotImplementedError

    def halfspaces(self, margin: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
        """``A f_c <= b`` (``W_c``, or an inner approximation when not :attr:`polytope_is_exact`)."""
        raise NotImplementedError

    def config_inequalities(self, f_c: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """``f_c in W_c`` as values ``<= 0`` scaled by :attr:`force_scale` (problem 3.33)."""
        return -self.slacks(f_c, margin)[0] / self.force_scale

    @property
    def force_scale(self) -> float:
        """Typical contact force [N], to scale ``f_c`` in the optimisers."""
        raise NotImplementedError

    # ---------------------------------------------------------------- helpers
    def preload(self, f_c: np.ndarray, margin: float) -> np.ndarray:
        """A start value of ``f_c`` made admissible where a kind needs a preload (default: as is)."""
        return np.asarray(f_c, dtype=float)

    def normal_tangential(self, f_c: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Normal component ``f_c . n_c`` and tangential magnitude of ``(N, rows)`` forces [N]."""
        F = np.atleast_2d(f_c)[:, :3]
        fn = F @ self.normal
        return fn, np.linalg.norm(F - np.outer(fn, self.normal), axis=1)

    def box_bounds(self) -> Optional[np.ndarray]:
        """Half-widths ``(rows,)`` when ``W_c`` is a box, else ``None``."""
        return None

    def tangential_bound(self, fn: np.ndarray) -> Optional[np.ndarray]:
        """Largest admissible tangential force at normal forces ``fn`` [N] for a set described by
        a normal/tangential split (cone, push-only contact), else ``None`` (for figures)."""
        return None

    def slack_scales(self, f_c0: np.ndarray) -> np.ndarray:
        """A typical range [N] ([N m]) of each constraint's slack at the nominal force ``f_c0``,
        to colour slacks relative to it (default: the force scale)."""
        return np.full(len(self.names()), max(self.force_scale, 1.0))

    def tangential_bound_label(self) -> str:
        """Name of :meth:`tangential_bound` in figures."""
        return "tangential bound"

    def describe(self) -> str:
        """One line for reports and tables."""
        raise NotImplementedError

    # ---------------------------------------------------------------- simulation
    def simulated(self, params, p0: np.ndarray, R0: np.ndarray, f0: np.ndarray):
        """The compliant model of this support in the closed-loop simulation (a spring of
        :mod:`wrenchplan.sim.springs` with ``params``, a :class:`~wrenchplan.sim.springs.ContactParams`),
        pre-loaded so that ``f0`` (``(rows,)`` [N] / [N; N m]) is produced at rest at the
        hand's pose ``(p0, R0)`` [m], world frame. A kind without one raises
        :class:`~wrenchplan.sim.springs.SimulationUnsupported` saying so (the default)."""
        from ..sim.springs import SimulationUnsupported

        raise SimulationUnsupported(f"the simulation has no model of a '{self.type}' support contact "
                                    f"with {self.rows} rows (it models box holds and Coulomb point contacts)")

    def simulated_description(self) -> str:
        """One line naming the model :meth:`simulated` gives (``"not simulated"`` without one)."""
        return "not simulated"

    def record(self) -> dict:
        """The fields stored in ``solution.json["contact"]`` (``type``, ``rows``, ``normal``, parameters)."""
        return {"type": self.type, "rows": self.rows, "normal": self.normal}

    def mesh_note(self) -> Optional[str]:
        """How meshes and volumes approximate ``W_c`` (``None`` when exact)."""
        return None
