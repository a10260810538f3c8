"""Checks of a task against its robot before anything is solved (issue 21, input sanity).

A task can be well-formed key by key and still contradict itself or the robot; these are
caught as bad input (exit 2) naming the key, before the IK spends seconds on them:

* a plane (the support surface where its kind has a solid side, the task object of
  ``task.surface``) must have the robot on its free side: the robot's *anchors* (its base
  joints and each arm's first actuated joint, which no arm motion can move) at the neutral
  configuration lie outside the solid
  ``{x : n . (x - p) >= 0}`` (``n`` the inward normal, robot -> surface). An anchor inside
  means the normal points the wrong way (flip it) or the plane cuts through the robot;
* ``support.contact_point`` must lie on ``X_c`` (within :data:`CONTACT_POINT_TOL`).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model import joint_path

CONTACT_POINT_TOL = 1e-3  # [m] distance of support.contact_point from X_c
SIDE_TOL = 1e-3  # [m] an anchor this deep in a plane's solid is on the wrong side


def anchors(model) -> dict:
    """``{joint name: world position}`` at the neutral configuration of the joints no arm
    motion moves: every joint above the first actuated joint of a chain, and that joint."""
    m = model.model
    act = {int(i) for i in model.act_idx}
    q = model.neutral()
    out = {}
    for j in range(1, m.njoints):
        if not any(m.joints[k].idx_v in act for k in joint_path(m, m.parents[j])):
            out[m.names[j]] = model.placement(q, m.getFrameId(m.names[j])).translation.copy()
    return out


def _inside(points: dict, plane):
    """The anchor deepest in the solid ``n . (x - p) >= 0`` of ``plane`` (a support
    :meth:`~wrenchplan.surfaces.base.Surface.side_plane`, a half-space or a panel), if any is deeper than
    SIDE_TOL; a bounded plane counts only the anchors in front of or behind its rectangle
    (a robot beside a table is below its top, not inside it)."""
    p, n = np.asarray(plane.point, dtype=float), np.asarray(plane.normal, dtype=float)
    u, ub, vb = getattr(plane, "u_axis", None), getattr(plane, "u_bounds", None), getattr(plane, "v_bounds", None)
    v = None if u is None else np.cross(n, u)

    def over(x) -> bool:
        if u is None:
            return True
        a, b = (x - p) @ u, (x - p) @ v
        return (ub is None or ub[0] <= a <= ub[1]) and (vb is None or vb[0] <= b <= vb[1])

    depth = {name: float(n @ (x - p)) for name, x in points.items() if over(x)}
    name = max(depth, key=depth.get) if depth else None
    return (name, depth[name]) if name is not None and depth[name] > SIDE_TOL else None


def check_task(task, model) -> None:
    """Raise :class:`InputError` (naming ``task.source`` and the key) for a plane with the
    robot on its solid side or a contact point off the support surface."""
    pts = anchors(model)
    s = task.surface
    side = s.side_plane()  # a plane support; a kind without a solid side gives None
    if side is not None:
        hit = _inside(pts, side)
        if hit is not None:
            raise InputError(f"the robot is on the solid side of the support plane: {hit[0]} is {hit[1]:.3f} m "
                             f"beyond it along support.normal {np.round(side.normal, 3).tolist()}, which must point from "
                             f"the robot into the surface; flip it to {(np.round(-side.normal, 3) + 0.0).tolist()} (or move "
                             "support.point)", task.source, "support.normal")
    wall = task.environment.task if task.environment is not None else None
    if wall is not None and getattr(wall, "normal", None) is not None:
        hit = _inside(pts, wall)
        if hit is not None:
            raise InputError(f"the robot is inside the task object: {hit[0]} is {hit[1]:.3f} m beyond its plane "
                             f"along task.surface.normal {np.round(wall.normal, 3).tolist()}, which must point from "
                             "the robot into the object; flip it, or move task.position (the plane passes through it)",
                             task.source, "task.surface.normal")
    if task.contact_point is not None:
        cp = np.asarray(task.contact_point, dtype=float)
        near = s.closest_point(cp)
        off = float(np.linalg.norm(cp - near))
        if off > CONTACT_POINT_TOL:
            raise InputError(f"{np.round(cp, 4).tolist()} is {off:.4f} m off the support surface X_c (tolerance "
                             f"{1000 * CONTACT_POINT_TOL:.0f} mm); the nearest point of X_c is "
                             f"{np.round(near, 4).tolist()}", task.source, "support.contact_point")
