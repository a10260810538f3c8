"""Which bodies are checked against which: the collision pairs and their kinds.

Robot-robot pairs exclude *adjacent* geometries (on the same rigid body, or on two rigid bodies
joined by one moving joint, the link-tree adjacency MoveIt uses) and the link pairs an SRDF or
the robot spec disables. Every robot geometry is checked against every environment body; the
tool links (the bodies rigidly fixed to a tool frame, up to but not including the moving link
they are mounted on) are *allowed to touch* their own surface: the support tool the support
body, the task tool the task object. Nothing else may touch anything.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Optional, Sequence, Set, Tuple

import pinocchio as pin

ROBOT_ROBOT = "robot-robot"
ROBOT_SUPPORT = "robot-support"
ROBOT_TASK = "robot-task"
ROBOT_OBSTACLE = "robot-obstacle"
SUPPORT_TOOL = "support-tool"  # allowed contact: support tool links vs the support body
TASK_TOOL = "task-tool"  # allowed contact: task tool links vs the task object
KINDS = (ROBOT_ROBOT, ROBOT_SUPPORT, ROBOT_TASK, ROBOT_OBSTACLE, SUPPORT_TOOL, TASK_TOOL)
CONTACT_KINDS = (SUPPORT_TOOL, TASK_TOOL)


@dataclass(frozen=True)
class Pair:
    """One checked pair: geometry indices ``a`` (robot), ``b`` (robot or environment), their
    names (robot: link name; environment: body name) and the kind."""

    a: int
    b: int
    name_a: str
    name_b: str
    kind: str


def rigid_bodies_up(model: pin.Model, frame: int) -> Tuple[int, ...]:
    """Body frames rigidly attached above ``frame``: walk up the frame tree through fixed
    joints until the frame of a moving joint (the last body returned is the moving link)."""
    out, cur = [], frame
    while True:
        f = model.frames[cur]
        if f.type == pin.FrameType.JOINT:
            break
        if f.type == pin.FrameType.BODY:
            out.append(cur)
        if cur == 0 or f.parentFrame == cur:
            break
        cur = f.parentFrame
    return tuple(out)


def tool_bodies(model: pin.Model, frame: int) -> Set[int]:
    """Body frames of a tool: the bodies fixed to ``frame`` below the moving link it is mounted
    on (the moving link itself only when the tool frame is on it directly), and every body
    rigidly hanging from those (e.g. a gripper's fingers locked at a value)."""
    up = rigid_bodies_up(model, frame)
    tool = set(up[:-1]) if len(up) > 1 else set(up)
    if len(up) <= 1:
        return tool
    joint = model.frames[frame].parentJoint
    for i, f in enumerate(model.frames):
        if f.type == pin.FrameType.BODY and f.parentJoint == joint and i not in tool:
            chain = rigid_bodies_up(model, i)
            if any(b in tool for b in chain):
                tool.add(i)
    return tool


def _joint_parent_link(model: pin.Model, joint: int) -> Optional[int]:
    for i, f in enumerate(model.frames):
        if f.type == pin.FrameType.JOINT and f.parentJoint == joint:
            return f.parentFrame
    return None


def adjacent(model: pin.Model, ga: pin.GeometryObject, gb: pin.GeometryObject) -> bool:
    """Same rigid body, or bodies joined by exactly one moving joint (link-tree adjacency)."""
    ja, jb = ga.parentJoint, gb.parentJoint
    if ja == jb:
        return True
    for (g1, j1), (g2, j2) in (((ga, ja), (gb, jb)), ((gb, jb), (ga, ja))):
        if model.parents[j2] == j1:
            link = _joint_parent_link(model, j2)
            if link is None:
                continue
            if g1.parentFrame in rigid_bodies_up(model, link) or link in rigid_bodies_up(model, g1.parentFrame):
                return True
    return False


def robot_pairs(model: pin.Model, geoms: Sequence[pin.GeometryObject],
                disabled: Iterable[Tuple[str, str]] = ()) -> Tuple[Pair, ...]:
    """Robot-robot pairs: all but the adjacent ones and the ``disabled`` link-name pairs."""
    off = {frozenset(p) for p in disabled}
    names = [model.frames[g.parentFrame].name for g in geoms]
    out = []
    for i in range(len(geoms)):
        for k in range(i + 1, len(geoms)):
            if names[i] == names[k] or frozenset((names[i], names[k])) in off:
                continue
            if adjacent(model, geoms[i], geoms[k]):
                continue
            out.append(Pair(i, k, names[i], names[k], ROBOT_ROBOT))
    return tuple(out)


def environment_pairs(model: pin.Model, geoms: Sequence[pin.GeometryObject], env_names: Sequence[str],
                      env_index: Sequence[int], support_tool: Set[int], task_tool: Set[int]) -> Tuple[Pair, ...]:
    """Every robot geometry against every environment body, tool contacts marked as allowed.

    Args:
        env_names: body names (``"support"``, ``"task"`` or an obstacle's name).
        env_index: their geometry indices.
        support_tool, task_tool: body-frame ids of the two tools (:func:`tool_bodies`).
    """
    out = []
    for i, g in enumerate(geoms):
        link = model.frames[g.parentFrame].name
        for name, j in zip(env_names, env_index):
            if name == "support":
                kind = SUPPORT_TOOL if g.parentFrame in support_tool else ROBOT_SUPPORT
            elif name == "task":
                kind = TASK_TOOL if g.parentFrame in task_tool else ROBOT_TASK
            else:
                kind = ROBOT_OBSTACLE
            out.append(Pair(i, j, link, name, kind))
    return tuple(out)
