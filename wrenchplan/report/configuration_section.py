"""The report's configuration section: the robot in ``q*`` and in the unoptimised state,
with the support surface, the task wall, the obstacles (:mod:`.bodies_section`), the closest
robot-body pair, the contact point and the nominal wrenches; then the "Bodies" table."""

from __future__ import annotations

import numpy as np

from ..collision.closest_pair import closest_body_pair
from ..contacts.base import tangent_basis
from ..palette import rgba01
from . import Heading, Paragraph, fmt_vec
from ..io.robot_geometry import RobotGeometry
from .bodies_section import bodies_blocks, closest_pair_text, plan_solids, state_clearances
from .robot_render import figure_configuration, rectangle

ARROW_LENGTH = 0.3  # [m] drawn for the largest nominal force of all states shown
BODY_PAIR_COLOUR = (0.8, 0.0, 0.0)
ROBOT_PAIR_COLOUR = (0.5, 0.0, 0.6)


def scene_surfaces(task, contact_point) -> list:
    """The support surface (its bounds, or 0.6 m around the contact point) and the task wall.

    The task wall is the task file's ``task.surface`` when it has one (0.6 m around the task
    point); otherwise it is drawn through ``xi_e^d`` facing the mean desired force (the tool
    pushes on it), or facing the support surface when that mean is zero, and labelled so.
    """
    s = task.surface
    cp = np.asarray(contact_point, float)
    out = []
    d = s.drawing(cp)  # the surface's own shape: a rectangle (filled, translucent) or a segment
    if "rectangle" in d:
        c, u, v, hu, hv = d["rectangle"]
        out.append({"corners": rectangle(c, u, v, hu, hv), "colour": (0.55, 0.45, 0.3, 0.3), "label": d["label"]})
    else:
        out.append({"segment": d["segment"], "colour": (0.55, 0.45, 0.3, 1.0), "label": d["label"]})
    wall = getattr(task.environment, "task", None) if task.environment is not None else None
    if wall is not None and getattr(wall, "normal", None) is not None:  # the task object of the task file
        n, label = np.asarray(wall.normal, float), "task object (task.surface)"
        origin = np.asarray(getattr(wall, "point", task.position), float)
    else:
        mean = np.asarray(task.wrench_set.vertices, float)[:, :3].mean(axis=0)
        n = mean if np.linalg.norm(mean) > 1e-6 else (-s.normal if s.normal is not None else np.array([1.0, 0, 0]))
        origin, label = np.asarray(task.position, float), "task wall (drawn: no task.surface in the task file)"
    n = n / np.linalg.norm(n)
    u, v = tangent_basis(n)
    centre = origin + ((task.position - origin) - ((task.position - origin) @ n) * n)
    out.append({"corners": rectangle(centre, u, v, 0.3, 0.3), "colour": (0.4, 0.5, 0.65, 0.25), "label": label})
    return out


def arrow_scale(task, f_cs) -> tuple:
    """One force-arrow scale [m/N] for every panel: ``ARROW_LENGTH`` for the largest of
    ``|f_e*|`` and the ``|f_c|`` of all states; returns ``(scale, largest force [N])``."""
    top = max([float(np.linalg.norm(task.wrench_set.nominal[:3]))]
              + [float(np.linalg.norm(np.asarray(f)[:3])) for f in f_cs] + [1e-9])
    return ARROW_LENGTH / top, top


def configuration_blocks(a, geo: RobotGeometry, to_figure) -> list:
    """Blocks of the configuration section (``a``: the analyses of ``report.build``)."""
    rec, task, model = a.record, a.opt.task, a.opt.model
    frames = (rec["task_frame"], rec["contact_frame"])
    surfaces = scene_surfaces(task, rec["contact"]["point"])
    k, top = arrow_scale(task, [rec["f_c"], rec["unoptimized"]["f_c"]])

    solids = plan_solids(task, rec["contact"]["point"])
    obstacles = [b for b in solids if b.name not in ("support", "task")]  # support and task: the surfaces above
    clear = {"opt": state_clearances(model, task, rec["q"]), "unopt": state_clearances(model, task, rec["unoptimized"]["q"])}

    def panel(r, title, view, pc, which):
        tool = task.position + pc.analysis.task_position_error
        f_e, f_c = np.asarray(task.wrench_set.nominal[:3]), np.asarray(r["f_c"][:3], float)
        segments = []
        pair = closest_pair_segment(clear[which])
        if pair is not None:
            segments.append(pair[:2] + (BODY_PAIR_COLOUR, "closest robot-body pair (collision meshes)"))
            title = f"{title}, closest body {1e3 * pair[2]:.0f} mm"
        cl = pc.verdict.clearance
        if cl is not None and cl.ran and cl.points and cl.kind == "robot-robot":
            pa, pb = (np.asarray(p, float) for p in cl.points)
            segments.append((pa, pb, ROBOT_PAIR_COLOUR, "closest robot-robot pair (collision meshes)"))
        return {"title": f"{title}\narrows: {ARROW_LENGTH:g} m = {top:.1f} N", "q": np.array(r["q"], float), "view": view,
                "segments": segments,
                "points": [(r["contact"]["point"], "k", "support contact point")],
                "arrows": [(tool, k * f_e, rgba01("W_e_d", 1.0)[:3], "f_e* on the task object"),
                           (np.array(r["contact"]["point"], float), k * f_c, rgba01("W_e_c", 1.0)[:3],
                            "f_c* on the support surface")]}

    q = np.array(rec["q"], float)
    q0 = q.copy()
    q0[model.flex_idx] = 0.0
    shift = model.placement(q, model.task_frame).translation - model.placement(q0, model.task_frame).translation
    unit = flex_unit(model)
    closest = closest_pair_text(clear["opt"], solids)
    text = (f"Base deflection q_f* = {fmt_vec(rec['q_f'], 4)} {unit} (flexible joints {', '.join(rec['flexible_joints'])}); "
            f"it moves the task frame by {1000 * np.linalg.norm(shift):.1f} mm against the rigid base. "
            f"Support contact point xi_c = {fmt_vec(rec['contact']['point'], 3)} m; "
            f"f_c* = {fmt_vec(rec['f_c'], 2)} {_contact_unit(rec)}. "
            f"Robot drawn from the plan's URDF (inputs/robot.urdf): {geo.mesh_source}; the grey lines are the kinematic "
            "skeleton (joint to joint), the only drawing of links without visual geometry. "
            f"Both figures use one force-arrow scale ({ARROW_LENGTH:g} m = {top:.1f} N) and the same axis limits in "
            "every panel." + (f" Obstacles: {', '.join(b.label[len('obstacle: '):] for b in obstacles)} (translucent "
                              "solids)." if obstacles else "")
            + (f" The red dashed segment joins the witness points of the closest robot-body pair "
               f"({closest} at q*)." if closest else ""))
    fig = figure_configuration(geo, [panel(rec, "optimized q*, oblique", (20, -60), a.opt, "opt"),
                                     panel(rec, "optimized q*, front (x-z)", (0, -90), a.opt, "opt")], surfaces,
                               "Optimized configuration q*", frames, obstacles)
    cmp = figure_configuration(geo, [panel(rec, "optimized q*", (20, -60), a.opt, "opt"),
                                     panel(rec["unoptimized"], "unoptimized q", (20, -60), a.unopt, "unopt")], surfaces,
                               "Optimized vs. unoptimized configuration (thesis Figs. 3.19a/c, 3.24a/c)", frames,
                               obstacles)
    return [Heading("Configuration"), Paragraph(text),
            to_figure("configuration", fig, "The robot in q* with the support surface, the task wall, the obstacles, the "
                      "closest robot-body pair, the contact point and the nominal wrenches (applied by the robot) as "
                      "arrows."),
            to_figure("configuration_optimized_vs_unoptimized", cmp, "Optimized q* (left) and the unoptimized "
                      "configuration (right), same arrow scale and axis limits."),
            *bodies_blocks(a, solids, clear["opt"])]


def closest_pair_segment(clearances) -> tuple:
    """``(point on the robot, point on the body, distance [m])`` of the closest robot-body pair, or ``None``."""
    pair = closest_body_pair(clearances)
    return None if pair is None else (pair[1].on_robot, pair[1].on_body, pair[1].distance)


def flex_unit(model) -> str:
    """Unit of ``q_f``: rad for revolute flexible joints, m for prismatic ones."""
    kinds = {"m" if model.is_prismatic(name) else "rad" for name in model.spec.flexible_joints}
    return "/".join(sorted(kinds)) if kinds else "rad"


def _contact_unit(rec: dict) -> str:
    return "[N; N; N; N m; N m; N m]" if rec["contact"].get("rows") == 6 else "N"
