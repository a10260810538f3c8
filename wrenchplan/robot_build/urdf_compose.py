"""Compose the planned robot as URDF text: the base chain of a :class:`BaseSpec` written as
URDF links and joints, robot URDFs mounted under it with a name prefix, extra named frames.

The result is plain URDF (``xml.etree``), so the model that is planned with can be written
next to the plan and loaded by any URDF tool (``pin.buildModelFromXML``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Iterable, List, Sequence, Set

import numpy as np

from .base_spec import BaseSpec, ExtraFrame, Mount, Pose, Segment

MOVABLE = ("revolute", "continuous", "prismatic")


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def sub(parent: ET.Element, tag: str, **attrib) -> ET.Element:
    return ET.SubElement(parent, tag, {k: str(v) for k, v in attrib.items()})


def fixed_joint(name: str, parent: str, child: str, pose: Pose) -> ET.Element:
    j = ET.Element("joint", name=name, type="fixed")
    sub(j, "origin", xyz=_vec(pose.xyz), rpy=_vec(pose.rpy))
    sub(j, "parent", link=parent)
    sub(j, "child", link=child)
    return j


def _movable(name: str, kind: str, parent: str, child: str, xyz, axis, joint) -> ET.Element:
    j = ET.Element("joint", name=name, type=kind)
    sub(j, "origin", xyz=_vec(xyz), rpy="0 0 0")
    sub(j, "parent", link=parent)
    sub(j, "child", link=child)
    sub(j, "axis", xyz=_vec(axis))
    sub(j, "limit", lower=_num(joint.lower), upper=_num(joint.upper), effort=_num(joint.effort),
        velocity=_num(joint.velocity))
    return j


def segment_link(seg: Segment) -> ET.Element:
    """``<link>`` with the segment's ``<inertial>`` (COM, mass, inertia in the rotated frame)."""
    lk = ET.Element("link", name=seg.name)
    if seg.mass > 0:
        inertial = sub(lk, "inertial")
        sub(inertial, "origin", xyz=_vec(seg.com), rpy=_vec(seg.inertia_rpy))
        sub(inertial, "mass", value=_num(seg.mass))
        I = seg.inertia
        sub(inertial, "inertia", ixx=_num(I[0, 0]), ixy=_num(I[0, 1]), ixz=_num(I[0, 2]),
            iyy=_num(I[1, 1]), iyz=_num(I[1, 2]), izz=_num(I[2, 2]))
    return lk


def base_elements(base: BaseSpec) -> List[ET.Element]:
    """Links and joints of ``world --origin--> seg_1 --> ... --> seg_n`` (thesis Fig. 2.3)."""
    out = [ET.Element("link", name=base.root)]
    parent, xyz = base.root, base.origin.xyz
    if base.origin_link is not None:
        out.append(ET.Element("link", name=base.origin_link))
        out.append(fixed_joint(f"{base.origin_link}_joint", base.root, base.origin_link, base.origin))
        parent, xyz = base.origin_link, np.zeros(3)
    elif np.any(base.origin.rpy):
        raise ValueError("a rotated base origin needs origin_link")
    for seg in base.segments:
        j = seg.joint
        at = np.asarray(xyz) + seg.offset
        if j.type == "fixed":
            out.append(segment_link(seg))
            out.append(fixed_joint(j.name, parent, seg.name, Pose(at)))
        elif j.type == "universal":
            mid = f"{seg.name}_cross"
            out.append(ET.Element("link", name=mid))
            out.append(_movable(f"{j.name}_x", "revolute", parent, mid, at, (1, 0, 0), j))
            out.append(segment_link(seg))
            out.append(_movable(f"{j.name}_y", "revolute", mid, seg.name, (0, 0, 0), (0, 1, 0), j))
        else:
            out.append(segment_link(seg))
            out.append(_movable(j.name, j.type, parent, seg.name, at, j.axis, j))
        parent, xyz = seg.name, np.array([0.0, 0.0, seg.length])
    return out


def robot_links(root: ET.Element) -> List[str]:
    return [lk.get("name") for lk in root.findall("link")]


def root_link(root: ET.Element) -> str:
    """The one link that is no joint's child."""
    children = {j.find("child").get("link") for j in root.findall("joint")}
    roots = [n for n in robot_links(root) if n not in children]
    if len(roots) != 1:
        raise ValueError(f"URDF must have exactly one root link, found {roots}")
    return roots[0]


def subtree(root: ET.Element, links: Iterable[str]) -> Set[str]:
    """``links`` and every link below them."""
    gone = set(links)
    grew = True
    while grew:
        grew = False
        for j in root.findall("joint"):
            if j.find("parent").get("link") in gone and j.find("child").get("link") not in gone:
                gone.add(j.find("child").get("link"))
                grew = True
    return gone


def prefixed_robot(urdf_text: str, prefix: str, remove_links: Sequence[str] = ()) -> tuple:
    """``(root link name, elements)`` of a robot URDF with ``prefix`` on every link, joint and
    top-level material name; ``remove_links`` and their subtrees dropped. ``<transmission>``
    and ``<gazebo>`` elements are dropped."""
    robot = ET.fromstring(urdf_text)
    root = root_link(robot)
    gone = subtree(robot, remove_links)
    materials = {m.get("name") for m in robot.findall("material")}
    out = []
    for el in robot:
        if not isinstance(el.tag, str) or el.tag not in ("link", "joint", "material"):
            continue
        if el.tag == "link" and el.get("name") in gone:
            continue
        if el.tag == "joint" and el.find("child").get("link") in gone:
            continue
        el = ET.fromstring(ET.tostring(el))  # deep copy
        el.tail = None
        el.set("name", prefix + el.get("name"))
        for tag in ("parent", "child"):
            node = el.find(tag)
            if node is not None:
                node.set("link", prefix + node.get("link"))
        mimic = el.find("mimic")
        if mimic is not None:
            mimic.set("joint", prefix + mimic.get("joint"))
        for mat in el.iter("material"):
            if el.tag == "link" and mat.get("name") in materials:
                mat.set("name", prefix + mat.get("name"))
        out.append(el)
    return prefix + root, out


class ComposeError(ValueError):
    """A composition problem; ``key`` is where it comes from in the spec (``base.mounts[1].parent``)."""

    def __init__(self, message: str, key: str) -> None:
        super().__init__(message)
        self.key = key


def _check_unique(elements: Sequence[ET.Element], key: str) -> None:
    for tag in ("link", "joint"):
        names = [e.get("name") for e in elements if e.tag == tag]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ComposeError(f"duplicate {tag} names {dup[:10]} (give each mount its own prefix)", key)


def compose_urdf(name: str, base: BaseSpec | None, mounts: Sequence[Mount],
                 frames: Sequence[ExtraFrame] = (), robot_text: str | None = None) -> str:
    """URDF text of the planned robot.

    Without a base, ``robot_text`` (one robot URDF) gets the extra ``frames``. With a base,
    every mount is fixed to its parent link with its pose. Raises :class:`ComposeError` for a
    parent link that does not exist or duplicate names.
    """
    if base is None:
        robot = ET.fromstring(robot_text)
        elements = [el for el in robot]
        for el in elements:
            el.tail = None
    else:
        robot = ET.Element("robot", name=name)
        elements = base_elements(base)
        _check_unique(elements, "base.segments")
        for i, m in enumerate(mounts):
            links = [e.get("name") for e in elements if e.tag == "link"]
            if m.parent not in links:
                raise ComposeError(f"mount parent link '{m.parent}' does not exist in the base or an earlier "
                                   f"mount (links: {', '.join(links[:30])})", f"base.mounts[{i}].parent")
            try:
                top, els = prefixed_robot(m.urdf_text, m.prefix, m.remove_links)
            except ValueError as exc:
                raise ComposeError(str(exc), f"base.mounts[{i}].urdf") from None
            gone = [n for n in m.remove_links if n not in robot_links(ET.fromstring(m.urdf_text))]
            if gone:
                raise ComposeError(f"links {gone} are not in the robot URDF", f"base.mounts[{i}].remove_links")
            elements.append(fixed_joint(m.name or f"{m.prefix}mount", m.parent, top, m.pose))
            elements.extend(els)
            _check_unique(elements, f"base.mounts[{i}].prefix")
    for i, fr in enumerate(frames):
        links = {e.get("name") for e in elements if e.tag == "link"}
        if fr.parent not in links:
            raise ComposeError(f"link '{fr.parent}' does not exist", f"frames[{i}].parent")
        elements.append(ET.Element("link", name=fr.name))
        elements.append(fixed_joint(f"{fr.name}_joint", fr.parent, fr.name, fr.pose))
        _check_unique(elements, f"frames[{i}].name")
    out = ET.Element("robot", dict(robot.attrib))
    out.extend(elements)
    ET.indent(out, space="  ")
    return '<?xml version="1.0" ?>\n' + ET.tostring(out, encoding="unicode") + "\n"
