"""What ``wrenchplan robot`` prints: the joint table, the usable frames, the total mass."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class JointRow:
    """One joint: ``kind`` flexible / actuated / locked; ``type`` revolute / prismatic;
    limits [rad] or [m]; ``K_f``, ``B_f`` the diagonal base stiffness [N m/rad or N/m] and
    damping; ``tau`` the torque limits [N m or N] of an actuated joint; ``value`` a locked
    joint's value."""

    name: str
    kind: str
    type: str
    lower: Optional[float] = None
    upper: Optional[float] = None
    K_f: Optional[float] = None
    B_f: Optional[float] = None
    tau: Optional[Tuple[float, float]] = None
    value: Optional[float] = None


@dataclass(frozen=True)
class RobotSummary:
    name: str
    joints: Tuple[JointRow, ...]
    frames: Tuple[str, ...]
    mass: float
    com: np.ndarray


def _type(model, name: str) -> str:
    short = model.joints[model.getJointId(name)].shortname()
    return "prismatic" if ("JointModelP" in short and "Planar" not in short) or "Prismatic" in short else "revolute"


def summarize(model) -> RobotSummary:
    """The :class:`RobotSummary` of a :class:`~wrenchplan.model.RobotModel` at its limits."""
    m, spec = model.model, model.spec
    rows = []
    for name in model.joint_names:
        i = m.joints[m.getJointId(name)].idx_q
        row = dict(name=name, type=_type(m, name), lower=float(model.q_lower[i]), upper=float(model.q_upper[i]))
        if name in spec.flexible_joints:
            k = spec.flexible_joints.index(name)
            row.update(kind="flexible", K_f=float(spec.K_f[k, k]), B_f=float(spec.B_f[k, k]))
        else:
            k = spec.actuated_joints.index(name)
            row.update(kind="actuated", tau=(float(model.tau_min[k]), float(model.tau_max[k])))
        rows.append(JointRow(**row))
    for name, value in spec.locked_joints.items():
        rows.append(JointRow(name=name, kind="locked", type="-", value=float(value)))
    frames = tuple(f.name for f in m.frames if f.type == pin.FrameType.BODY)
    data = m.createData()
    pin.centerOfMass(m, data, pin.neutral(m))
    return RobotSummary(spec.name, tuple(rows), frames, float(pin.computeTotalMass(m)), np.array(data.com[0]))
