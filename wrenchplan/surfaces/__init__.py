"""Supporting surfaces ``X_c`` by task-file name (``support.surface``; thesis 3.33b ``xi_c in X_c``).

Adding a kind (a pipe, a disc): one new module with a :class:`~.base.Surface` subclass, plus
one line in :data:`SURFACE_KINDS`. Nothing else in wrenchplan names a kind: the parser, the
configuration problem, the input checks, the collision body and the report ask the surface.
"""

from __future__ import annotations

from typing import Dict, Type

import numpy as np

from .bar import BarSurface
from .base import Surface
from .plane import PlaneSurface

SURFACE_KINDS: Dict[str, Type[Surface]] = {
    PlaneSurface.kind: PlaneSurface,
    BarSurface.kind: BarSurface,
}


def register_surface_kind(cls: Type[Surface]) -> Type[Surface]:
    """Register a further kind (e.g. from a plugin or a test); returns ``cls``."""
    SURFACE_KINDS[cls.kind] = cls
    return cls


def surface_from_record(record: dict) -> Surface:
    """The surface of a :meth:`~.base.Surface.to_record` record (its ``kind`` from :data:`SURFACE_KINDS`)."""
    kind = record.get("kind")
    if kind not in SURFACE_KINDS:
        raise ValueError(f"unknown surface kind {kind!r}; valid: {', '.join(SURFACE_KINDS)}")
    return SURFACE_KINDS[kind].from_record(record)


def closest_point(surface: Surface, p: np.ndarray) -> np.ndarray:
    """Point of ``X_c`` nearest to ``p`` [m] (:meth:`~.base.Surface.closest_point`)."""
    return surface.closest_point(p)


def surface_error(surface: Surface, p: np.ndarray) -> float:
    """Distance from ``p`` to ``X_c`` [m] (:meth:`~.base.Surface.distance`)."""
    return surface.distance(p)


__all__ = ["Surface", "PlaneSurface", "BarSurface", "SURFACE_KINDS", "register_surface_kind",
           "surface_from_record", "closest_point", "surface_error"]
