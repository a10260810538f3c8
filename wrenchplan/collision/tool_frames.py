"""Is a contact frame placed where its own hand lets it touch? (issue 21, item 4)

A support or task frame pushes along its z axis (its approach direction): at the contact the
surface is the plane through the frame's origin normal to z, and every body of the hand that
is not a tool link (:func:`~wrenchplan.collision.pairs.tool_bodies`, allowed to touch) must
stay ``clearance`` behind that plane (the clearance rows). A body reaching ``h`` [m] along z
beyond the frame's origin (``h > 0``: the frame sits inside it; ``-clearance < h <= 0``: in front
of it but within the clearance band) needs the frame moved ``h + clearance`` further out along z.

The hand's bodies are those whose extent along the frame's z does not depend on the
configuration: the bodies rigidly fixed to the frame's moving link and, up the chain, the
links beyond every joint that rotates about an axis parallel to z (a UR5's ``tool0`` sits on
``wrist_3_link``, and ``wrist_3_joint`` turns about that z, so ``wrist_2_link`` counts too). The
extents are those of the fitted capsules, the bodies the optimiser's rows and the IK's
repulsion use (they contain the meshes, so a frame clear of the capsules is clear of the meshes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Set, Tuple

import numpy as np
import pinocchio as pin

from .pairs import tool_bodies

PARALLEL_TOL = 1e-6  # |axis x z| below which a joint axis counts as parallel to z


@dataclass(frozen=True)
class ToolFrameWarning:
    """A contact frame within its hand's bodies along its z axis.

    Attributes:
        role: ``support`` or ``task``.
        frame: the frame's name.
        link: the hand's link that reaches furthest along z.
        reach: how far that link's capsule reaches beyond the frame's origin along z [m]
            (``> 0``: the frame sits inside it).
        clearance: the required clearance [m].
    """

    role: str
    frame: str
    link: str
    reach: float
    clearance: float

    @property
    def offset(self) -> float:
        """How far the frame must move out along its z to clear the hand by ``clearance`` [m]."""
        return self.reach + self.clearance

    @property
    def offset_mm(self) -> int:
        """:attr:`offset` in whole millimetres, rounded up (a frame moved this far is clear)."""
        return int(np.ceil(1e3 * self.offset - 1e-9))

    def message(self) -> str:
        where = (f"sits {1e3 * self.reach:.0f} mm inside {self.link}'s collision body along its z" if self.reach > 0
                 else f"is {-1e3 * self.reach:.0f} mm in front of {self.link}'s collision body along its z, "
                      f"within the clearance")
        return (f"{self.role} frame {self.frame} {where}: put the frame >= {self.offset_mm} mm further out along z "
                f"(clearance {1e3 * self.clearance:.0f} mm; a spec frame with parent: {self.frame}, "
                f"xyz: [0, 0, {self.offset_mm / 1e3:g}])")

    def to_dict(self) -> dict:
        return {"role": self.role, "frame": self.frame, "link": self.link, "reach": float(self.reach),
                "clearance": float(self.clearance), "offset": float(self.offset),
                "offset_mm": self.offset_mm, "message": self.message()}


def _joint_axis_world(model: pin.Model, data: pin.Data, joint: int) -> Optional[np.ndarray]:
    """The rotation axis of a 1-DoF revolute joint in the world (kinematics computed), else ``None``."""
    if model.joints[joint].nv != 1:
        return None
    J = pin.getJointJacobian(model, data, joint, pin.WORLD)[:, model.joints[joint].idx_v]
    w = J[3:]
    n = np.linalg.norm(w)
    return None if n < 1e-9 else w / n


def hand_bodies(model: pin.Model, data: pin.Data, frame: int) -> Set[int]:
    """Body frames whose extent along ``frame``'s z is fixed (see the module docstring);
    ``data`` holds the kinematics and joint Jacobians of some configuration."""
    z = data.oMf[frame].rotation[:, 2]
    joints, joint = [], model.frames[frame].parentJoint
    while True:
        joints.append(joint)
        axis = _joint_axis_world(model, data, joint) if joint > 0 else None
        if axis is None or np.linalg.norm(np.cross(axis, z)) > PARALLEL_TOL:
            break
        joint = model.parents[joint]
    return {i for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY and f.parentJoint in joints}


def check_tool_frame(model: pin.Model, geoms: Sequence[pin.GeometryObject], fits: Sequence, frame: int, role: str,
                     clearance: float, q: np.ndarray) -> Optional[ToolFrameWarning]:
    """The warning for one frame, or ``None`` when its hand's non-tool bodies stay at least
    ``clearance`` [m] behind the plane through its origin normal to its z (capsules ``fits`` of
    the ``geoms``, evaluated at ``q``; the result does not depend on ``q``)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    hand = hand_bodies(model, data, frame) - tool_bodies(model, frame)
    oMf = data.oMf[frame]
    worst: Tuple[float, str] = (-np.inf, "")
    for g, fit in zip(geoms, fits):
        if g.parentFrame not in hand:
            continue
        fMg = oMf.actInv(data.oMf[g.parentFrame] * g.placement)
        reach = max(fMg.act(np.asarray(fit.a))[2], fMg.act(np.asarray(fit.b))[2]) + fit.radius
        if reach > worst[0]:
            worst = (float(reach), model.frames[g.parentFrame].name)
    if worst[0] <= -clearance:
        return None
    return ToolFrameWarning(role, model.frames[frame].name, worst[1], worst[0], float(clearance))


def check_tool_frames(robot, geoms: Sequence[pin.GeometryObject], fits: Sequence,
                      clearance: float) -> Tuple[ToolFrameWarning, ...]:
    """The warnings of a :class:`~wrenchplan.model.RobotModel`'s support and task frames."""
    out = []
    q = robot.neutral()
    for frame, role in ((robot.support_frame, "support"), (robot.task_frame, "task")):
        w = check_tool_frame(robot.model, geoms, fits, frame, role, clearance, q)
        if w is not None:
            out.append(w)
    return tuple(out)
