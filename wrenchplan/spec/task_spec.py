"""Task specification: pose, desired wrench set, supporting surface, contact model, margins."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from ..arrays import readonly
from ..contacts.base import ContactModel
from ..surfaces.base import Surface
from ..environment import Environment


#: the contact model of a task (one class per kind, :mod:`wrenchplan.contacts`)
ContactSpec = ContactModel

# ``Surface`` (the type of ``TaskSpec.surface``, one class per kind, :mod:`wrenchplan.surfaces`)
# is re-exported for the readers that import it from here
__all__ = ["ContactSpec", "Surface", "Margins", "WrenchSet", "SolverOptions", "TaskSpec", "unique_rows"]


@dataclass(frozen=True)
class Margins:
    """Safety margins of the inclusion check (3.22, 3.25).

    Attributes:
        torque: subtracted from every torque limit [N m].
        contact: required slack of the contact constraints [N].
        wrench_ball: radius ``eps`` of the ball added to ``W_e^d`` [N] (and [N m] for moments).
        clearance: minimum distance between bodies that may not touch [m] (issue 12).
    """

    torque: float = 0.0
    contact: float = 0.0
    wrench_ball: float = 0.0
    clearance: float = 0.02


def unique_rows(V, rel_tol: float = 1e-12) -> np.ndarray:
    """The rows of ``V`` without repeats (first occurrence kept, order preserved): a simplex
    with a zero delta lists ``f_e*`` once, not twice."""
    V = np.atleast_2d(np.asarray(V, dtype=float))
    tol = rel_tol * max(1.0, float(np.abs(V).max())) if V.size else 0.0
    keep = []
    for i, v in enumerate(V):
        if not any(np.abs(v - V[j]).max() <= tol for j in keep):
            keep.append(i)
    return V[keep]


@dataclass(frozen=True)
class WrenchSet:
    """Desired task wrench set ``W_e^d`` (3.4) as absolute vertices ``(N, n_e)`` (repeated
    vertices are dropped).

    Attributes:
        vertices: absolute wrenches applied by the tool [N] / [N m].
        nominal: ``f_e*``.
        kind: how it was given (``simplex``, ``vertices``, ``box``, ``cone``, ``samples``).
    """

    vertices: np.ndarray
    nominal: np.ndarray
    kind: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "vertices", readonly(unique_rows(self.vertices)))
        object.__setattr__(self, "nominal", readonly(self.nominal))

    @property
    def dim(self) -> int:
        return self.vertices.shape[1]


@dataclass(frozen=True)
class SolverOptions:
    """Weights, tolerances and budgets of the solve pipeline (thesis 3.33, 3.34, 3.38)."""

    seed: int = 0
    w_tau: float = 1.0
    w_fc: float = 1.0
    w_geo: float = 1e-6
    #: weight of ``|q - q_start|^2`` [1/rad^2] in (3.33), ``q_start`` the round's start (the IK
    #: solution in round 0): not in the thesis, see :mod:`wrenchplan.solve.restoration`
    w_posture: float = 1.0
    max_evals_config: int = 3000
    max_evals_stiffness: int = 1500
    xtol_rel: float = 1e-4
    ftol_rel: float = 1e-6
    pose_tol: float = 1e-4
    ik_max_steps: int = 4000
    ik_seeds: int = 6
    K_a_full: bool = False
    restoration_rounds: int = 4
    capacity_in_round0: bool = True
    min_stiffness_eig: Optional[float] = None
    max_deflection: float = 0.05
    #: how COBYLA meets the equalities of (3.33): "chart" (tangent coordinates of their
    #: manifold, :mod:`wrenchplan.solve.config_chart`, the default) or "projection" (each full-space
    #: point projected, the formulation before issue 11)
    coordinates: str = "chart"


@dataclass(frozen=True)
class TaskSpec:
    """A task: where the tool must be, which wrenches it must exert, what supports the robot.

    Attributes:
        name: task name.
        robot_file: robot spec YAML.
        position: desired tool position ``xi_e^d`` [m].
        orientation: desired tool rotation matrix, or ``None`` (position only).
        task_rows: 3 (force) or 6 (wrench) task space.
        wrench_set: ``W_e^d``.
        surface: supporting surface ``X_c`` (a :class:`~wrenchplan.surfaces.base.Surface` kind).
        contact: contact model.
        margins: inclusion margins.
        solver: solve options.
        contact_point: preferred contact point for the IK, or ``None``.
        environment: the bodies the robot must keep clear of (support body, task object,
            obstacles; :mod:`wrenchplan.environment`), or ``None`` (nothing checked).
        mapping: the task mapping this spec was parsed from (a map point's overrides
            included): what a results folder stores as its task copy.
        source: the task file.
    """

    name: str
    robot_file: Path
    position: np.ndarray
    orientation: Optional[np.ndarray]
    task_rows: int
    wrench_set: WrenchSet
    surface: Surface
    contact: ContactSpec
    margins: Margins = field(default_factory=Margins)
    solver: SolverOptions = field(default_factory=SolverOptions)
    contact_point: Optional[np.ndarray] = None
    source: str = "<task>"
    environment: Optional[Environment] = None
    mapping: Optional[Mapping] = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("position", "orientation", "contact_point"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
