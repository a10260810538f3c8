"""Read a task YAML (``tasks/*.yaml``) into a :class:`~wrenchplan.spec.task_spec.TaskSpec`."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

from ..statics import wrench_set as ws
from ..contacts import KINDS, ContactModel
from ..rotations import quaternion_to_matrix, rpy_to_matrix
from ..spec.task_spec import Margins, SolverOptions, TaskSpec
from ..surfaces import SURFACE_KINDS, Surface
from .environment_file import SUPPORT_KEYS, TASK_KEYS, TOP_KEYS, parse_environment
from .schema import Section, load_mapping

KEYS = ("name", "robot", "description", "task", "wrench_set", "support", "contact", "margins", "solver") + TOP_KEYS
SET_KEYS = {
    "simplex": ("type", "nominal", "deltas"),
    "vertices": ("type", "nominal", "vertices"),
    "box": ("type", "nominal", "half_widths"),
    "cone": ("type", "nominal", "axis", "max_push", "tangential", "facets"),
    "samples": ("type", "samples", "weights"),
}


def _orientation(sec: Section):
    if not sec.has("orientation"):
        return None
    o = sec.section("orientation")
    o.allow(("rpy", "matrix", "quaternion"))
    if len(o.data) != 1:
        raise sec.error("orientation", "give exactly one of rpy, matrix, quaternion")
    if o.has("rpy"):
        return rpy_to_matrix(*o.array("rpy", (3,)))
    if o.has("quaternion"):
        x, y, z, w = o.array("quaternion", (4,), unit=True)
        return quaternion_to_matrix(x, y, z, w)
    R = o.array("matrix", (3, 3))
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise o.error("matrix", "is not a rotation matrix")
    return R


def _wrench_set(sec: Section, rows: int):
    kind = sec.string("type", choices=tuple(SET_KEYS))
    sec.allow(SET_KEYS[kind])
    vec = (rows,)
    if kind == "simplex":
        result = ws.simplex_set(sec.array("nominal", vec), sec.array("deltas", (None, rows)))
    elif kind == "vertices":
        nominal = sec.array("nominal", vec) if sec.has("nominal") else None
        result = ws.vertex_set(sec.array("vertices", (None, rows)), nominal)
    elif kind == "box":
        half = sec.array("half_widths", vec)
        if np.any(half <= 0):
            raise sec.error("half_widths", "must all be > 0")
        result = ws.box_set(sec.array("nominal", vec), half)
    elif kind == "cone":
        if rows != 3:
            raise sec.error("type", "a cone set is for a force task space (task.space: force)")
        facets = sec.number("facets", 8, integer=True, low=3)
        nominal, axis, push = sec.array("nominal", vec), sec.array("axis", (3,), unit=True), sec.number("max_push")
        along = float(nominal @ axis)  # ``unit=True``: axis is normalised
        if not push > along:  # the ring must lie beyond f_e* along the axis: a push, not a pull
            raise sec.error("max_push", f"must exceed the nominal force along the axis ({along:g} N), got {push:g} N")
        result = ws.cone_set(nominal, axis, push, sec.number("tangential", positive=True), facets)
    else:
        samples = sec.array("samples", (None, rows))
        weights = sec.array("weights", (len(samples),)) if sec.has("weights") else None
        if weights is not None and (np.any(weights < 0) or weights.sum() <= 0):
            raise sec.error("weights", "must be >= 0 with a positive sum")
        why = ws.degeneracy(samples)
        if why:
            raise sec.error("samples", "degenerate wrench set: " + why)
        result = ws.sample_set(samples, weights)
    why = ws.degeneracy(result.vertices)
    if why:
        key = {"simplex": "deltas", "vertices": "vertices", "box": "half_widths", "cone": "tangential", "samples": "samples"}[kind]
        raise sec.error(key, f"degenerate wrench set ({kind}): " + why)
    return result


def _surface(sec: Section) -> Surface:
    """``support:``: the kind by ``surface`` (:data:`wrenchplan.surfaces.SURFACE_KINDS`), which
    parses its own keys."""
    kind = SURFACE_KINDS[sec.string("surface", choices=tuple(SURFACE_KINDS))]
    sec.allow(("surface",) + kind.keys + ("contact_point",) + SUPPORT_KEYS)
    return kind.from_section(sec)


def _contact(sec: Section, surface: Surface) -> ContactModel:
    """``contact:``: the kind by ``type`` (:data:`wrenchplan.contacts.KINDS`), rows, normal."""
    kind = KINDS[sec.string("type", choices=tuple(KINDS))]
    sec.allow(kind.keys)
    rows = sec.number("rows", 3, integer=True)
    if rows not in (3, 6):
        raise sec.error("rows", f"must be 3 (point force) or 6 (grip wrench), got {rows}", ("3", "6"))
    if sec.has("normal"):
        normal = sec.array("normal", (3,), unit=True)
    elif surface.normal is not None:
        normal = surface.normal
    elif kind.needs_normal:
        raise sec.error("normal", f"a {kind.type} contact on a bar needs the inward normal")
    else:
        normal = np.array([0.0, 0.0, 1.0])
    return kind.from_section(sec, rows, normal)


def _solver(sec: Section) -> SolverOptions:
    sec.allow(("seed", "weights", "max_evals", "xtol_rel", "pose_tol", "ik_max_steps", "ik_seeds", "K_a",
               "restoration_rounds", "min_stiffness_eig", "max_deflection", "capacity_in_round0", "coordinates"))
    w = sec.section("weights", {})
    w.allow(("tau", "f_c", "geo", "posture"))
    ev = sec.section("max_evals", {})
    ev.allow(("config", "stiffness"))
    d = SolverOptions()
    return SolverOptions(
        seed=sec.number("seed", d.seed, integer=True, low=0),
        w_tau=w.number("tau", d.w_tau, low=0), w_fc=w.number("f_c", d.w_fc, low=0), w_geo=w.number("geo", d.w_geo, low=0),
        w_posture=w.number("posture", d.w_posture, low=0),
        max_evals_config=ev.number("config", d.max_evals_config, integer=True, positive=True),
        max_evals_stiffness=ev.number("stiffness", d.max_evals_stiffness, integer=True, positive=True),
        xtol_rel=sec.number("xtol_rel", d.xtol_rel, positive=True),
        pose_tol=sec.number("pose_tol", d.pose_tol, positive=True),
        ik_max_steps=sec.number("ik_max_steps", d.ik_max_steps, integer=True, positive=True),
        ik_seeds=sec.number("ik_seeds", d.ik_seeds, integer=True, positive=True),
        K_a_full=sec.string("K_a", "diagonal", choices=("diagonal", "full")) == "full",
        restoration_rounds=sec.number("restoration_rounds", d.restoration_rounds, integer=True, low=0),
        min_stiffness_eig=sec.number("min_stiffness_eig", positive=True) if sec.has("min_stiffness_eig") else None,
        max_deflection=sec.number("max_deflection", d.max_deflection, positive=True),
        capacity_in_round0=sec.boolean("capacity_in_round0", d.capacity_in_round0),
        coordinates=sec.string("coordinates", d.coordinates, choices=("projection", "chart")),
    )


def read_task(path: Path) -> TaskSpec:
    """Parse and validate a task file; the robot path is relative to the task file."""
    path = Path(path)
    return task_from_mapping(load_mapping(path), path)


def task_from_mapping(data: dict, path: Path) -> TaskSpec:
    """Parse and validate an already-loaded task mapping as if it were the file ``path``
    (relative paths are taken relative to ``path``'s folder; errors name ``path``)."""
    path = Path(path)
    sec = Section(data, path)
    sec.allow(KEYS)
    robot = (path.parent / sec.string("robot")).resolve()
    if not robot.is_file():
        raise sec.error("robot", f"robot spec not found: {robot}")
    t = sec.section("task")
    t.allow(("position", "orientation", "space") + TASK_KEYS)
    rows = 3 if t.string("space", "force", choices=("force", "wrench")) == "force" else 6
    wset = _wrench_set(sec.section("wrench_set"), rows)
    s = sec.section("support")
    surface = _surface(s)
    cp = s.array("contact_point", (3,)) if s.has("contact_point") else None
    m = sec.section("margins", {})
    m.allow(("torque", "contact", "wrench_ball", "clearance"))
    margins = Margins(m.number("torque", 0.0, low=0), m.number("contact", 0.0, low=0), m.number("wrench_ball", 0.0, low=0),
                      m.number("clearance", Margins.clearance, low=0))
    position = t.array("position", (3,))
    return TaskSpec(
        name=sec.label("name"), robot_file=robot, position=position,
        orientation=_orientation(t), task_rows=rows, wrench_set=wset, surface=surface,
        contact=_contact(sec.section("contact"), surface), margins=margins,
        solver=_solver(sec.section("solver", {})), contact_point=cp, source=str(path),
        environment=parse_environment(sec, surface, position), mapping=copy.deepcopy(dict(data)),
    )
