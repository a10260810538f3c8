"""Read the ``base:`` and ``frames:`` sections of a robot spec into
:class:`~wrenchplan.robot_build.base_spec.BaseSpec` and its mounts (see the README), and the
mounts' own SRDFs (``base.mounts[*].srdf``, :func:`read_mount_srdfs`)."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, List, Tuple

import numpy as np

from ..robot_build.base_spec import (JOINT_TYPES, BaseJoint, BaseSpec, ExtraFrame, Mount, Pose, Segment,
                                     inertia_problem)
from .schema import Section

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
BASE_KEYS = ("root", "origin", "origin_link", "segments", "mounts")
SEGMENT_KEYS = ("name", "joint", "offset", "length", "mass", "com", "inertia", "inertia_rpy")
JOINT_KEYS = ("name", "type", "axis", "actuated", "stiffness", "damping", "limits", "effort", "velocity")
MOUNT_KEYS = ("urdf", "prefix", "parent", "pose", "remove_links", "name", "srdf")


def read_pose(sec: Section, name: str) -> Pose:
    """``{xyz: [3], rpy: [3]}`` (both optional) [m], [rad]."""
    if not sec.has(name):
        return Pose()
    p = sec.section(name)
    p.allow(("xyz", "rpy"))
    return Pose(p.array("xyz", (3,), [0.0, 0.0, 0.0]), p.array("rpy", (3,), [0.0, 0.0, 0.0]))


def _items(sec: Section, name: str) -> List[Section]:
    value = sec.raw(name)
    if not isinstance(value, list) or not value:
        raise sec.error(name, "must be a non-empty list")
    return [Section(v, sec.file, f"{sec.key(name)}[{i}]") for i, v in enumerate(value)]


def _per_dof(sec: Section, name: str, n: int, positive: bool) -> Tuple[float, ...]:
    arr = np.atleast_1d(sec.array(name))
    if arr.ndim != 1 or arr.size not in (1, n):
        raise sec.error(name, f"must be one value or {n} values (one per DoF)")
    if positive and np.any(arr <= 0):
        raise sec.error(name, f"must be > 0, got {arr.tolist()}")
    if np.any(arr < 0):
        raise sec.error(name, f"must be >= 0, got {arr.tolist()}")
    return tuple(float(x) for x in np.broadcast_to(arr, (n,)))


def read_joint(sec: Section, default_name: str) -> BaseJoint:
    sec.allow(JOINT_KEYS)
    kind = sec.string("type", choices=JOINT_TYPES)
    name = sec.string("name", default_name)
    actuated = sec.boolean("actuated", False)
    n = {"universal": 2, "fixed": 0}.get(kind, 1)
    axis = np.array([0.0, 0.0, 1.0])
    if kind in ("revolute", "prismatic"):
        raw = sec.raw("axis")
        axis = np.array(AXES[raw]) if isinstance(raw, str) and raw in AXES else sec.array("axis", (3,), unit=True)
    stiffness = damping = ()
    effort = 0.0
    if n and not actuated:
        stiffness = _per_dof(sec, "stiffness", n, positive=True)
        damping = _per_dof(sec, "damping", n, positive=False) if sec.has("damping") else (0.0,) * n
    elif n:
        for key in ("stiffness", "damping"):
            if sec.has(key):
                raise sec.error(key, "an actuated (stage) joint has no base stiffness; its K_a is planned")
        effort = sec.number("effort", positive=True)
    limits = sec.array("limits", (2,), [-0.3, 0.3])
    if not limits[0] < limits[1]:
        raise sec.error("limits", f"must be [lower, upper] with lower < upper, got {limits.tolist()}")
    return BaseJoint(name=name, type=kind, axis=axis, actuated=actuated, stiffness=stiffness, damping=damping,
                     lower=float(limits[0]), upper=float(limits[1]), effort=effort,
                     velocity=sec.number("velocity", 1.0, positive=True))


def read_inertia(sec: Section, name: str) -> np.ndarray:
    """6 values ``[ixx, iyy, izz, ixy, ixz, iyz]`` or a 3x3 matrix [kg m^2]."""
    arr = sec.array(name)
    if arr.shape == (6,):
        ixx, iyy, izz, ixy, ixz, iyz = arr
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    if arr.shape == (3, 3):
        return arr
    raise sec.error(name, f"must be [ixx, iyy, izz, ixy, ixz, iyz] or a 3x3 matrix, got shape {arr.shape}")


def read_segment(sec: Section, index: int) -> Segment:
    sec.allow(SEGMENT_KEYS)
    name = sec.string("name", f"base_link{index + 1}")
    mass = sec.number("mass")
    if mass < 0:
        raise sec.error("mass", f"must be >= 0, got {mass}")
    inertia = read_inertia(sec, "inertia") if sec.has("inertia") else np.zeros((3, 3))
    problem = inertia_problem(mass, inertia)
    if problem:
        raise sec.error("inertia", problem)
    return Segment(name=name, joint=read_joint(sec.section("joint"), f"base_j{index + 1}"),
                   offset=sec.array("offset", (3,), [0.0, 0.0, 0.0]), length=sec.number("length", 0.0, low=0.0),
                   mass=mass, com=sec.array("com", (3,), [0.0, 0.0, 0.0]), inertia=inertia,
                   inertia_rpy=sec.array("inertia_rpy", (3,), [0.0, 0.0, 0.0]))


def read_mount(sec: Section, load_urdf: Callable[[Section, str], str]) -> Mount:
    sec.allow(MOUNT_KEYS)
    return Mount(urdf_text=load_urdf(sec, "urdf"), prefix=sec.string("prefix", ""), parent=sec.string("parent"),
                 pose=read_pose(sec, "pose"), remove_links=sec.strings("remove_links", []),
                 name=sec.string("name") if sec.has("name") else None)


def read_base(sec: Section, load_urdf: Callable[[Section, str], str]) -> Tuple[BaseSpec, Tuple[Mount, ...]]:
    """The base chain and its mounts; ``load_urdf(section, key)`` returns a URDF's text."""
    sec.allow(BASE_KEYS)
    segments = tuple(read_segment(s, i) for i, s in enumerate(_items(sec, "segments")))
    origin = read_pose(sec, "origin")
    origin_link = sec.string("origin_link") if sec.has("origin_link") else None
    if origin_link is None and np.any(origin.rpy):
        raise sec.error("origin", "a rotated origin needs origin_link (the link at the origin)")
    base = BaseSpec(root=sec.string("root", "world"), origin=origin, origin_link=origin_link, segments=segments)
    mounts = tuple(read_mount(s, load_urdf) for s in _items(sec, "mounts"))
    return base, mounts


def read_mount_srdfs(sec: Section, resolve: Callable[[Section, str], Path]) -> Tuple[Tuple[Path, str], ...]:
    """``((srdf path, prefix), ...)`` of the mounts of the ``base`` section ``sec`` that name an
    ``srdf`` (``resolve(section, key)`` finds the file): its pairs are the mount's links, named
    with its ``prefix``."""
    return tuple((resolve(m, "srdf"), m.string("prefix", "")) for m in _items(sec, "mounts") if m.has("srdf"))


def read_frames(sec: Section, name: str) -> Tuple[ExtraFrame, ...]:
    """``[{name, parent, xyz, rpy}, ...]``: named frames fixed to existing links."""
    if not sec.has(name):
        return ()
    out = []
    for item in _items(sec, name):
        item.allow(("name", "parent", "xyz", "rpy"))
        out.append(ExtraFrame(item.string("name"), item.string("parent"),
                              Pose(item.array("xyz", (3,), [0.0, 0.0, 0.0]), item.array("rpy", (3,), [0.0, 0.0, 0.0]))))
    return tuple(out)
