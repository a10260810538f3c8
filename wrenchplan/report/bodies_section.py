"""The bodies the planner knew about (support body, task object, every obstacle): their solids
for the figures and the scene, their clearance to the robot in a state, and the report's
"Bodies" table (issue 26).

The clearances are the collision model's own mesh distances
(:func:`wrenchplan.collision.closest_pair.body_clearances`: the closest robot link per body,
signed, with witness points); solution.json stores only the closest pair per pair kind.
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

from ..collision.clearance import collision_model
from ..collision.closest_pair import BodyClearance, body_clearances, closest_body_pair
from . import Heading, Paragraph, Table
from .body_solids import BodySolid, environment_solids


def plan_solids(task, contact_point) -> Sequence[BodySolid]:
    """The solids of ``task.environment``: a half-space support drawn on the support surface's
    rectangle (as the figures draw ``X_c``), a half-space task object on 0.3 m around the task point."""
    drawn = task.surface.drawing(np.asarray(contact_point, float))
    return environment_solids(task.environment, drawn.get("rectangle"), task.position)


def state_clearances(model, task, q) -> Tuple[BodyClearance, ...]:
    """Per body of the task's environment: the closest robot link at ``q`` (empty: not checked)."""
    return body_clearances(collision_model(model, task), np.asarray(q, float))


def labels_of(solids: Sequence[BodySolid]) -> dict:
    """``{environment body name: drawn label}`` (``support`` -> ``support body``, ...)."""
    return {s.name: s.label for s in solids}


def closest_pair_text(clearances, solids) -> Optional[str]:
    """``link / body label: d mm`` of the closest robot-body pair, or ``None``."""
    pair = closest_body_pair(clearances)
    if pair is None:
        return None
    body, ld = pair
    return f"{ld.link} / {labels_of(solids).get(body, body)}: {1e3 * ld.distance:.1f} mm"


def _mm(d: float) -> str:
    return f"{1e3 * d:.1f}"


def bodies_blocks(a, solids: Sequence[BodySolid], clearances: Sequence[BodyClearance]) -> list:
    """The "Bodies" subsection: one row per body with its kind, size and pose, its clearance at
    ``q*`` [mm] and the closest robot link, the required clearance, the tool's allowed contact;
    then the closest robot-body pair and the closest pair overall (solution.json)."""
    task = a.opt.task
    required = float(task.margins.clearance)
    cm = collision_model(a.opt.model, task)
    by_name = {c.body: c for c in clearances}
    rows = []
    for s in solids:
        c = by_name.get(s.name)
        if c is None:
            reason = cm.reason if cm is not None and cm.reason else "no collision model"
            clear, link, tool = f"not checked ({reason})", "-", "-"
        else:
            clear = _mm(c.closest.distance) if c.closest is not None else "n/a (only tool links are checked)"
            link = c.closest.link if c.closest is not None else "-"
            tool = ("-" if c.tool is None else
                    f"{c.tool.link}: {_mm(c.tool.distance)} (may touch, down to {_mm(-c.allowed_depth)})")
        rows.append([s.label, s.kind, s.description, clear, link, _mm(required), tool])
    blocks = [Heading("Bodies", 3),
              Table("bodies", ["body", "kind", "size and pose", "clearance at q* (mm)", "closest robot link",
                               "required clearance (mm)", "tool contact at q* (mm)"], rows,
                    "Every body the planner checked the robot against (the task file's support body, task.surface "
                    "and environment), drawn in the configuration figures and in scene.glb ('bodies'). Clearance: the "
                    "signed distance [mm] between the collision meshes of the closest robot link that may not touch "
                    "the body and the body (negative: penetration); required: the task's margins.clearance [mm]; the "
                    "tool link holding or pushing the body may touch it down to the allowed contact depth.")]
    text = closest_pair_text(clearances, solids)
    cl = a.verdicts["optimized"].clearance
    lines = []
    if text is not None:
        lines.append(f"Closest robot-body pair at q*: {text} (required {_mm(required)} mm), drawn as the red dashed "
                     "segment between its witness points in the configuration figures and as 'closest pair' in "
                     "scene.glb.")
    if cl is not None and cl.ran and cl.min_distance is not None and cl.pair:
        lines.append(f"Closest pair overall (solution.json, robot-robot pairs included): {cl.pair[0]} / {cl.pair[1]} "
                     f"({cl.kind}) {_mm(cl.min_distance)} mm.")
    if lines:
        blocks.append(Paragraph(" ".join(lines)))
    return blocks
