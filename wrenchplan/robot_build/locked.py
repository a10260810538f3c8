"""Locked joints: a movable URDF joint turned into a fixed one at a value.

A revolute (or continuous) joint with origin ``T_o`` and unit axis ``a`` locked at ``v`` [rad]
becomes a fixed joint with origin ``T_o * (R(a, v), 0)``; a prismatic joint locked at ``v``
[m] becomes ``T_o * (I, a v)``. This is the kinematics of pinocchio's ``buildReducedModel``,
written back as URDF so the reduced model has a URDF text of its own.
"""

from __future__ import annotations

import fnmatch
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, Mapping, Sequence, Tuple

import numpy as np
import pinocchio as pin

from .urdf_compose import MOVABLE


@dataclass(frozen=True)
class UrdfJoint:
    """A movable joint as the URDF declares it (limits ``None`` when absent)."""

    name: str
    type: str
    lower: float | None
    upper: float | None


def movable_joints(urdf_text: str) -> Tuple[UrdfJoint, ...]:
    """The revolute, continuous and prismatic joints of a URDF, in file order."""
    out = []
    for j in ET.fromstring(urdf_text).findall("joint"):
        if j.get("type") not in MOVABLE:
            continue
        lim = j.find("limit")
        lo = hi = None
        if lim is not None and j.get("type") != "continuous":
            lo, hi = float(lim.get("lower", 0.0)), float(lim.get("upper", 0.0))
        out.append(UrdfJoint(j.get("name"), j.get("type"), lo, hi))
    return tuple(out)


def expand_patterns(patterns: Mapping[str, float], joints: Sequence[str]) -> Tuple[Dict[str, float], list]:
    """``({joint: value}, [patterns matching nothing])`` for exact names or glob patterns.

    An exact name wins over a pattern; two patterns matching one joint must agree.
    """
    out: Dict[str, float] = {}
    unmatched = []
    for pat, value in patterns.items():
        hits = [j for j in joints if fnmatch.fnmatchcase(j, pat)]
        if not hits:
            unmatched.append(pat)
        for j in hits:
            if j in patterns and pat != j:
                continue
            if j in out and out[j] != value:
                raise ValueError(f"joint '{j}' is locked at {out[j]} and at {value} (pattern '{pat}')")
            out[j] = float(value)
    order = {j: i for i, j in enumerate(joints)}
    return dict(sorted(out.items(), key=lambda kv: order[kv[0]])), unmatched


def _origin(joint: ET.Element) -> pin.SE3:
    o = joint.find("origin")
    xyz = np.fromstring(o.get("xyz", "0 0 0"), sep=" ") if o is not None else np.zeros(3)
    rpy = np.fromstring(o.get("rpy", "0 0 0"), sep=" ") if o is not None else np.zeros(3)
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def lock_joints(urdf_text: str, values: Mapping[str, float]) -> str:
    """The URDF with every joint of ``values`` fixed at its value (names must exist)."""
    robot = ET.fromstring(urdf_text)
    by_name = {j.get("name"): j for j in robot.findall("joint")}
    for name, value in values.items():
        j = by_name[name]
        axis_el = j.find("axis")
        axis = np.fromstring(axis_el.get("xyz"), sep=" ") if axis_el is not None else np.array([1.0, 0.0, 0.0])
        axis = axis / np.linalg.norm(axis)
        kind = j.get("type")
        if kind == "prismatic":
            motion = pin.SE3(np.eye(3), axis * value)
        else:
            motion = pin.SE3(pin.AngleAxis(value, axis).matrix(), np.zeros(3))
        T = _origin(j) * motion
        for tag in ("origin", "axis", "limit", "dynamics", "mimic", "calibration", "safety_controller"):
            for el in j.findall(tag):
                j.remove(el)
        o = ET.Element("origin", xyz=" ".join(repr(float(x)) for x in T.translation),
                       rpy=" ".join(repr(float(x)) for x in pin.rpy.matrixToRpy(T.rotation)))
        j.insert(0, o)
        j.set("type", "fixed")
        j.insert(0, ET.Comment(f" {kind} joint locked by wrenchplan at {value!r} {'m' if kind == 'prismatic' else 'rad'} "))
    ET.indent(robot, space="  ")
    return '<?xml version="1.0" ?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
