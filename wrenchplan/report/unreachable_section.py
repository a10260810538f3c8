"""The report of an unreachable task (``unreachable.json``, issue 21): the verdict banner with
the diagnosed causes, and the robot where the IK got stuck next to the pose it reaches once
the blocking constraint is lifted, with the targets and the closest pair of bodies drawn."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Optional

import numpy as np

from ..collision.clearance import collision_model
from ..solve.diagnosis import errors_text
from ..io.plan_inputs import input_changes
from ..io.robot_file import read_robot_spec
from ..io.robot_geometry import load_robot_geometry
from ..io.task_file import read_task
from ..model import RobotModel
from ..surfaces import closest_point
from . import Banner, Bullets, Document, Heading, Paragraph, to_figure
from .configuration_section import scene_surfaces
from .html import render_html
from .markdown import figure_path, render_markdown
from .robot_render import figure_configuration

OBSTACLE_RGBA = (0.75, 0.2, 0.2, 0.25)


def obstacle_surfaces(environment) -> list:
    """The obstacles of ``environment`` for :func:`figure_configuration`: a box (or panel) as its
    six faces, a cylinder as its axis, a half-space as a 1 m square around its point."""
    from ..environment import Box, Cylinder, HalfSpace, Panel
    from ..contacts.base import tangent_basis
    from .robot_render import rectangle

    out = []
    for ob in (environment.obstacles if environment is not None else ()):
        label = f"obstacle '{ob.name}'"
        if isinstance(ob, Panel):
            ob = ob.box()
        if isinstance(ob, Box):
            R, h = np.asarray(ob.rotation, float), np.asarray(ob.half_extents, float)
            for i in range(3):
                j, k = (i + 1) % 3, (i + 2) % 3
                for sign in (-1.0, 1.0):
                    out.append({"corners": rectangle(ob.center + sign * h[i] * R[:, i], R[:, j], R[:, k], h[j], h[k]),
                                "colour": OBSTACLE_RGBA, "label": label})
        elif isinstance(ob, Cylinder):
            out.append({"segment": np.vstack([ob.point, ob.end]), "colour": OBSTACLE_RGBA[:3] + (1.0,), "label": label})
        elif isinstance(ob, HalfSpace):
            u, v = tangent_basis(ob.normal)
            out.append({"corners": rectangle(ob.point, u, v, 0.5, 0.5), "colour": OBSTACLE_RGBA, "label": label})
    return out


LIFTED = {"collision": "without the collision repulsion", "joint-limit": "with the joint limits widened"}


def _panel(model, task, cm, q, title: str) -> dict:
    pin_q = np.asarray(q, dtype=float)
    support = closest_point(task.surface, model.placement(pin_q, model.support_frame).translation)
    panel = {"title": title, "q": pin_q, "view": (20, -60), "arrows": [], "segments": [],
             "points": [(task.position, "r", "task target (task.position)"),
                        (task.contact_point if task.contact_point is not None else support, "k", "support target")]}
    if cm is not None and cm.ran:
        rep = cm.mesh_report(pin_q)
        if rep.points is not None and rep.min_distance is not None:
            pa, pb = (np.asarray(p, float) for p in rep.points)
            panel["segments"].append((pa, pb, (0.8, 0.0, 0.0), "closest pair (collision meshes)"))
            panel["title"] += f"\nclosest pair {rep.pair[0]} / {rep.pair[1]}: {1000 * rep.min_distance:.0f} mm"
    return panel


def make_unreachable_report(folder: Path, record: dict, display_folder: Optional[Path] = None) -> Dict[str, bytes]:
    """Every file of the report of the unreachable-results ``folder`` (its ``record``)."""
    folder = Path(folder)
    shown = Path(display_folder) if display_folder is not None else folder
    inputs = record["inputs"]
    task = read_task(folder / inputs["task"]["copy"])
    model = RobotModel(read_robot_spec(folder / inputs["robot"]["copy"]))
    d = record["diagnosis"]
    causes = d["causes"]
    doc = Document(f"wrenchplan report: {record['task_name']} on {record['robot']}")
    lines = [f"{c['kind']}: {c['message']} (key `{c['key']}` of `{Path(c['file']).name}`)" for c in causes]
    lines += [f"input changed since the solve: {c}" for c in input_changes(folder, inputs)]
    doc.add(Banner("unreachable", False, record["message"], lines))
    doc.add(Heading("Why"), Paragraph(
        f"No IK seed ({d['seeds']} tried) brought both frames to their targets; the best run's errors: "
        f"{errors_text(d['errors'])}. "
        "The diagnosis ran the IK again from that run's configuration with one constraint class lifted at a time "
        f"(collision repulsion, joint limits) and measured the reach ({d['seconds']:.2f} s)."),
        Bullets([f"**{c['kind']}** (`{c['key']}`): {c['message']}" for c in causes] or ["no cause found"]))
    cm = collision_model(model, task)
    panels = [_panel(model, task, cm, d["q_best"], "best IK pose (blocked)")]
    lifted = LIFTED.get(causes[0]["kind"]) if causes else None
    if d.get("q_unblocked") is not None and lifted:
        panels.append(_panel(model, task, cm, d["q_unblocked"], f"the pose reached {lifted}"))
    geo = load_robot_geometry(model)
    surfaces = scene_surfaces(task, task.contact_point if task.contact_point is not None else task.surface.point)
    surfaces += obstacle_surfaces(task.environment)
    fig = figure_configuration(geo, panels, surfaces, "Where the IK got stuck",
                               (record["task_frame"], record["contact_frame"]))
    doc.add(Heading("Configuration"), to_figure("unreachable_configuration", fig,
            "The best IK pose" + (f" (left) and the pose reached {lifted} (right)" if len(panels) > 1 else "")
            + ", with the task and support targets and the closest pair of bodies."))
    doc.add(Heading("Files"), Bullets([
        f"`{shown}/unreachable.json`: the diagnosis, the best IK configuration (`diagnosis.q_best`) and the pose "
        "without the blocking constraint (`diagnosis.q_unblocked`).",
        "`inputs/`: the task, robot spec and URDF the solve used."]))
    files = {figure_path(f): f.png for f in doc.figures}
    files.update({figure_path(f, "svg"): f.svg for f in doc.figures if f.svg is not None})
    files["report.md"] = render_markdown(doc).encode("utf-8")
    files["report.html"] = render_html(doc).encode("utf-8")
    return files
