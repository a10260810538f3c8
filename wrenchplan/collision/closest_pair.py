"""Per environment body: the robot link closest to it at a state, the signed distance and the
witness points, for the report's body table, figures and scene (issue 26).

The clearance summary of the verdict (:mod:`.clearance`) keeps one closest pair per pair kind;
the report lists every body (support body, task object, each obstacle) with its own closest
link, so it asks the collision model again here. The numbers are those of
:meth:`~wrenchplan.collision.CollisionModel.mesh_report`: the exact mesh distance when apart,
the convex hulls' penetration depth (negative) when touching; nothing here changes what the
solve stores. The model's own query data is not touched (a fresh ``GeometryData``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import pinocchio as pin

from .model import CollisionModel, _fresh_guess_data
from .pairs import CONTACT_KINDS

TOUCHING = 1e-9  # [m] a mesh distance at or below this is a contact: the hulls' penetration is taken


@dataclass(frozen=True)
class LinkDistance:
    """One robot link against one body: ``link`` (robot link name), ``kind`` (pair kind),
    signed ``distance`` [m] (negative: penetration depth), witness points ``on_robot`` and
    ``on_body`` in the world [m]."""

    link: str
    kind: str
    distance: float
    on_robot: np.ndarray
    on_body: np.ndarray


@dataclass(frozen=True)
class BodyClearance:
    """The clearance of one environment body at a state.

    Attributes:
        body: the body's name (``support``, ``task`` or the obstacle's name).
        closest: the closest robot link that may NOT touch the body, or ``None`` when every
            checked link is allowed to (or none is checked).
        tool: the closest tool link allowed to touch it (the support tool on the support
            body, the task tool on the task object), or ``None``.
        allowed_depth: how deep that tool may indent the body [m] (0 without a tool).
    """

    body: str
    closest: Optional[LinkDistance]
    tool: Optional[LinkDistance] = None
    allowed_depth: float = 0.0


def body_clearances(cm: CollisionModel, q: np.ndarray) -> Tuple[BodyClearance, ...]:
    """One :class:`BodyClearance` per body of ``cm.environment.bodies()`` (in that order) at
    ``q``; empty when the check cannot run (no collision geometry)."""
    if cm is None or not cm.ran:
        return ()
    q = np.asarray(q, dtype=float)
    data, gd = cm.model.createData(), _fresh_guess_data(cm.mesh_geometry)
    pin.updateGeometryPlacements(cm.model, data, cm.mesh_geometry, gd, q)
    hull = None
    out = []
    for i, body in enumerate(cm.environment.bodies()):
        index = cm.n_robot + i
        best = {False: None, True: None}  # per "is a tool contact"
        for k, p in enumerate(cm.pairs):
            if p.b != index:
                continue
            res = pin.computeDistance(cm.mesh_geometry, gd, k)
            d = float(res.min_distance)
            if d <= TOUCHING:  # touching or overlapping: the hulls' signed distance, as mesh_report
                hull = cm.hull_distances(q) if hull is None else hull
                d = min(float(hull[k]), 0.0)
            tool = p.kind in CONTACT_KINDS
            if best[tool] is None or d < best[tool].distance:
                best[tool] = LinkDistance(p.name_a, p.kind, d, np.array(res.getNearestPoint1()),
                                          np.array(res.getNearestPoint2()))
        depth = cm.depth[best[True].kind] if best[True] is not None else 0.0
        out.append(BodyClearance(body.name, best[False], best[True], float(depth)))
    return tuple(out)


def closest_body_pair(clearances: Tuple[BodyClearance, ...]) -> Optional[Tuple[str, LinkDistance]]:
    """``(body name, link distance)`` of the robot-body pair (that may not touch) closest of all."""
    found = [(c.body, c.closest) for c in clearances if c.closest is not None]
    return min(found, key=lambda bc: bc[1].distance) if found else None
