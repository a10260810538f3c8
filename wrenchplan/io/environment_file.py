"""Read the environment of a task file and the collision keys of a robot spec (issue 12).

Task-file keys (all optional; what a missing key means):

* ``support.body`` (read by the surface kind,
  :meth:`~wrenchplan.surfaces.base.Surface.support_body`): ``half_space`` or ``panel`` for a
  plane support, ``cylinder`` or ``capsule`` for a bar. Default for a plane: the whole half-space behind the plane (a wall;
  the safe choice: on bilateral_III the left wrist passes the edge of the u/v contact region
  140 mm behind the plane), or a panel when ``support.thickness`` [m] is given (the panel
  spans the u/v bounds and is that deep behind the plane; ``body: panel`` alone: 0.05 m).
  Default for a bar: a cylinder of ``support.radius`` [m] (default 0.02) around the segment.
  ``support.body: none`` removes the support body (not checked).
* ``task.surface``: the task object, a plane through ``task.position`` with the inward
  ``normal`` (robot -> object): ``{normal: [1, 0, 0]}`` is a half-space, adding ``u_axis``,
  ``u_bounds``, ``v_bounds`` (and ``thickness``, default 0.05) makes it a panel; ``point``
  overrides the plane's point. Missing: no task object is checked.
* ``environment``: a list of obstacles, each a mapping with ``type`` and an optional ``name``:
  ``half_space`` (``point``, ``normal`` into the solid), ``panel`` (as ``task.surface`` plus
  ``point``), ``box`` (``center``, ``half_extents``, optional ``rpy`` [rad]), ``cylinder`` /
  ``capsule`` (``point``, ``end``, ``radius``). Missing: no obstacles.

Robot-spec key ``collision`` (optional): ``srdf`` (path relative to the spec, or
``example-robot-data:<path under its robots/ folder>`` as for ``urdf``), ``srdf_prefixes`` (link-name
prefixes the SRDF's names are mapped to, e.g. ``[left_, right_]`` for two Pandas built from
one SRDF), ``disabled_pairs`` (a list of ``[link_a, link_b]``), ``auto_pairs`` (``false``: no
automatic set-up of the pairs for a spec that declares none), see :func:`parse_collision_keys`.
A mount of a composed robot may name its own ``srdf`` (``base.mounts[*].srdf``), mapped to its
``prefix`` (:func:`resolve_srdf`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Tuple

import numpy as np
import pinocchio as pin

from ..environment import DEFAULT_PANEL_THICKNESS, Box, Cylinder, Environment, HalfSpace, Panel
from ..errors import InputError
from .base_file import read_mount_srdfs
from .schema import Section

SUPPORT_KEYS = ("body", "thickness", "radius")  # keys this module reads in ``support``
TASK_KEYS = ("surface",)  # keys this module reads in ``task``
TOP_KEYS = ("environment",)  # top-level keys this module reads
COLLISION_KEYS = ("srdf", "srdf_prefixes", "disabled_pairs", "auto_pairs")
OBSTACLE_KEYS = {
    "half_space": ("type", "name", "point", "normal"),
    "panel": ("type", "name", "point", "normal", "u_axis", "u_bounds", "v_bounds", "thickness"),
    "box": ("type", "name", "center", "half_extents", "rpy"),
    "cylinder": ("type", "name", "point", "end", "radius"),
    "capsule": ("type", "name", "point", "end", "radius"),
}


def parse_environment(sec: Section, support_surface, task_position: np.ndarray) -> Environment:
    """The :class:`~wrenchplan.environment.Environment` of a task file.

    Args:
        sec: the task file's top-level mapping.
        support_surface: the parsed :class:`~wrenchplan.surfaces.base.Surface` of ``support``
            (its kind reads ``support.body``/``thickness``/``radius``:
            :meth:`~wrenchplan.surfaces.base.Surface.support_body`).
        task_position: ``task.position`` [m].
    """
    support, depth = support_surface.support_body(sec.section("support"))  # the kind's solid body
    task = _task_surface(sec.section("task"), task_position)
    obstacles = []
    items = sec.raw("environment", [])
    if not isinstance(items, list):
        raise sec.error("environment", "must be a list of obstacles")
    for i, item in enumerate(items):
        obstacles.append(_obstacle(Section(item, sec.file, sec.key(f"environment[{i}]")), f"obstacle_{i}"))
    try:
        return Environment(support, task, tuple(obstacles), depth)
    except ValueError as exc:
        raise sec.error("environment", str(exc)) from None


def _task_surface(t: Section, task_position) -> Optional[object]:
    if not t.has("surface"):
        return None
    s = t.section("surface")
    s.allow(("point", "normal", "u_axis", "u_bounds", "v_bounds", "thickness"))
    point = s.array("point", (3,)) if s.has("point") else np.asarray(task_position, dtype=float)
    if s.has("u_axis") or s.has("u_bounds") or s.has("v_bounds") or s.has("thickness"):
        return _panel(s, point, "task")
    return HalfSpace(point, s.array("normal", (3,), unit=True), "task")


def _panel(s: Section, point, name: str) -> Panel:
    n = s.array("normal", (3,), unit=True)
    u = s.array("u_axis", (3,), unit=True)
    if np.linalg.norm(u - (u @ n) * n) < 1e-6:
        raise s.error("u_axis", "must not be parallel to the normal")
    bounds = []
    for key in ("u_bounds", "v_bounds"):
        b = s.array(key, (2,))
        if b[1] <= b[0]:
            raise s.error(key, "must be [min, max] with min < max")
        bounds.append((float(b[0]), float(b[1])))
    thickness = s.number("thickness", DEFAULT_PANEL_THICKNESS, positive=True)
    return Panel(point, n, u, bounds[0], bounds[1], thickness, name)


def _obstacle(s: Section, default_name: str):
    kind = s.string("type", choices=tuple(OBSTACLE_KEYS))
    s.allow(OBSTACLE_KEYS[kind])
    name = s.string("name", default_name)
    if name in ("support", "task"):
        raise s.error("name", f"'{name}' is reserved for the support body / task object")
    if kind == "half_space":
        return HalfSpace(s.array("point", (3,)), s.array("normal", (3,), unit=True), name)
    if kind == "panel":
        return _panel(s, s.array("point", (3,)), name)
    if kind == "box":
        half = s.array("half_extents", (3,))
        if np.any(half <= 0):
            raise s.error("half_extents", f"must all be > 0, got {half.tolist()}")
        R = pin.rpy.rpyToMatrix(*s.array("rpy", (3,))) if s.has("rpy") else np.eye(3)
        return Box(s.array("center", (3,)), R, half, name)
    a, b = s.array("point", (3,)), s.array("end", (3,))
    if np.linalg.norm(b - a) < 1e-6:
        raise s.error("end", "must differ from 'point' (zero length)")
    return Cylinder(a, b, s.number("radius", positive=True), kind == "capsule", name)


# ------------------------------------------------------------------ robot-spec side
@dataclass(frozen=True)
class CollisionKeys:
    """The robot spec's ``collision`` section: SRDF path and prefixes, explicit disabled pairs,
    whether pairs are set up automatically when none are declared, and the mounts' SRDFs
    ``((path, prefix), ...)``."""

    srdf: Optional[Path] = None
    srdf_prefixes: Tuple[str, ...] = ("",)
    disabled_pairs: Tuple[Tuple[str, str], ...] = ()
    auto_pairs: bool = True
    mount_srdfs: Tuple[Tuple[Path, str], ...] = ()

    @property
    def declared(self) -> bool:
        """The spec declares its pairs: an SRDF (its own or a mount's) or listed pairs."""
        return self.srdf is not None or bool(self.mount_srdfs) or bool(self.disabled_pairs)


def resolve_srdf(sec: Section, key: str, spec_dir: Path, share_dir: Optional[Path] = None) -> Path:
    """The SRDF file named by ``sec[key]``: ``example-robot-data:<path under its robots/>``
    (``share_dir`` its share folder), ``example-robot-data/<path>``, or a path relative to the spec."""
    text = sec.string(key)
    if text.startswith("example-robot-data:") and share_dir is not None:  # as robot_file's urdf key
        srdf = Path(share_dir) / "example-robot-data" / "robots" / text[len("example-robot-data:"):]
    elif text.startswith("example-robot-data/") and share_dir is not None:
        srdf = Path(share_dir) / text
    else:
        srdf = (Path(spec_dir) / text).resolve()
    if not srdf.is_file():
        raise sec.error(key, f"SRDF file not found: {srdf}")
    return srdf


def parse_collision_keys(sec: Section, spec_dir: Path, share_dir: Optional[Path] = None,
                         mount_srdfs: Tuple[Tuple[Path, str], ...] = ()) -> CollisionKeys:
    """Parse ``collision: {srdf, srdf_prefixes, disabled_pairs, auto_pairs}`` of a robot spec
    (``sec`` is that section). ``share_dir`` resolves an ``example-robot-data:`` SRDF path;
    ``mount_srdfs`` are the mounts' SRDFs with their prefixes (read by the caller)."""
    sec.allow(COLLISION_KEYS)
    srdf = resolve_srdf(sec, "srdf", spec_dir, share_dir) if sec.has("srdf") else None
    prefixes = sec.strings("srdf_prefixes", [""])
    if sec.has("srdf_prefixes") and srdf is None:
        raise sec.error("srdf_prefixes", "maps the names of collision.srdf, and there is none")
    pairs = parse_disabled_pairs(sec.raw("disabled_pairs", []), sec.file, sec.key("disabled_pairs"))
    return CollisionKeys(srdf, tuple(prefixes), pairs, sec.boolean("auto_pairs", True), tuple(mount_srdfs))


def spec_collision_keys(spec: Section, spec_dir: Path, share_dir: Optional[Path] = None) -> CollisionKeys:
    """The collision keys of a whole robot spec (``spec`` its top-level mapping): its
    ``collision`` section and the SRDFs of its ``base.mounts``."""
    mounts = ()
    if spec.has("base"):
        mounts = read_mount_srdfs(spec.section("base"), lambda s, key: resolve_srdf(s, key, spec_dir, share_dir))
    return parse_collision_keys(spec.section("collision", {}), spec_dir, share_dir, mounts)


def parse_disabled_pairs(value, file=None, key: str = "disabled_pairs") -> Tuple[Tuple[str, str], ...]:
    """A list of ``[link_a, link_b]`` name pairs (the links whose collision is not checked)."""
    if not isinstance(value, list):
        raise InputError("must be a list of [link_a, link_b] pairs", file, key)
    out = []
    for i, pair in enumerate(value):
        if not (isinstance(pair, (list, tuple)) and len(pair) == 2 and all(isinstance(p, str) for p in pair)):
            raise InputError(f"must be a pair of link names, got {pair!r}", file, f"{key}[{i}]")
        out.append((pair[0], pair[1]))
    return tuple(out)


def read_srdf_disabled_pairs(path: Path, prefixes: Sequence[str] = ("",)) -> Tuple[Tuple[str, str], ...]:
    """The ``<disable_collisions link1 link2>`` pairs of an SRDF, each mapped to every prefix
    (``panda_link3`` -> ``left_panda_link3``, ``right_panda_link3`` for ``[left_, right_]``)."""
    try:
        root = ET.parse(str(path)).getroot()
    except (ET.ParseError, OSError) as exc:
        raise InputError(f"cannot read the SRDF: {exc}", path) from None
    out = []
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if a and b:
            out.extend((p + a, p + b) for p in prefixes)
    return tuple(out)


def collision_disabled_pairs(keys: CollisionKeys) -> Tuple[Tuple[str, str], ...]:
    """All link pairs not checked: the SRDF's (mapped to the prefixes), each mount's SRDF's
    (mapped to its prefix) and the listed ones."""
    srdf = read_srdf_disabled_pairs(keys.srdf, keys.srdf_prefixes) if keys.srdf is not None else ()
    mounts = tuple(p for path, prefix in keys.mount_srdfs for p in read_srdf_disabled_pairs(path, (prefix,)))
    return srdf + mounts + tuple(keys.disabled_pairs)
