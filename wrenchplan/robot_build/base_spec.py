"""The elastic base of a robot spec as data (thesis Fig. 2.3, Table 3.1).

A base is a serial chain of rigid *segments*. Segment ``i`` hangs from its *joint*, placed at
``offset`` in the frame of segment ``i-1`` (the base ``origin`` for the first), with the
previous segment's ``length`` added along its z axis. A joint is

* ``revolute`` / ``prismatic`` about / along ``axis`` (one joint), or
* ``universal``: two revolute joints at the same point, about x then y (names ``<name>_x``,
  ``<name>_y``; a massless link between them), or
* ``fixed``.

Elastic joints (``actuated: false``) carry a stiffness ``K_f`` [N m/rad or N/m] and damping
``B_f`` [N m s/rad or N s/m] per DoF and become ``flexible_joints``; ``actuated: true`` joints
(a stage) carry an ``effort`` limit [N m or N] and become ``actuated_joints``.

Robots are mounted on a segment (or on any link of an earlier mount) by :class:`Mount`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

JOINT_TYPES = ("revolute", "universal", "prismatic", "fixed")


def _frozen(arr) -> np.ndarray:
    out = np.array(arr, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Pose:
    """A rigid placement ``xyz`` [m] and roll-pitch-yaw ``rpy`` [rad] (URDF convention)."""

    xyz: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rpy: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "xyz", _frozen(self.xyz))
        object.__setattr__(self, "rpy", _frozen(self.rpy))


@dataclass(frozen=True)
class BaseJoint:
    """The joint at the bottom of a segment.

    Attributes:
        name: joint name (``universal``: the prefix of ``<name>_x``, ``<name>_y``).
        type: one of :data:`JOINT_TYPES`.
        axis: unit axis of a revolute/prismatic joint in the segment frame.
        actuated: a stage joint (actuated) instead of an elastic one.
        stiffness: ``K_f`` per DoF [N m/rad] or [N/m] (elastic joints).
        damping: ``B_f`` per DoF [N m s/rad] or [N s/m] (elastic joints).
        lower, upper: position limits [rad] or [m].
        effort: torque/force limit [N m] or [N] (``0`` for elastic joints).
        velocity: velocity limit written to the URDF [rad/s] or [m/s].
    """

    name: str
    type: str
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    actuated: bool = False
    stiffness: Tuple[float, ...] = ()
    damping: Tuple[float, ...] = ()
    lower: float = -0.3
    upper: float = 0.3
    effort: float = 0.0
    velocity: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", _frozen(self.axis))

    @property
    def dof_names(self) -> Tuple[str, ...]:
        """Names of the 1-DoF URDF joints this joint becomes."""
        if self.type == "fixed":
            return ()
        if self.type == "universal":
            return (f"{self.name}_x", f"{self.name}_y")
        return (self.name,)


@dataclass(frozen=True)
class Segment:
    """A rigid base segment (link) of the chain.

    Attributes:
        name: link name.
        joint: the joint that carries it.
        offset: position of its joint in the previous segment frame, beyond that segment's
            ``length`` along z [m].
        length: distance from its joint to the next joint along its z axis [m].
        mass: [kg], >= 0.
        com: centre of mass in the segment frame [m].
        inertia: 3x3 inertia about the COM [kg m^2], expressed in a frame rotated by
            ``inertia_rpy`` from the segment frame (Table 3.1 gives it along the link).
        inertia_rpy: [rad].
    """

    name: str
    joint: BaseJoint
    offset: np.ndarray
    length: float
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    inertia_rpy: np.ndarray

    def __post_init__(self) -> None:
        for name in ("offset", "com", "inertia", "inertia_rpy"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))


@dataclass(frozen=True)
class Mount:
    """A robot URDF mounted under a link of the base.

    Attributes:
        urdf_text: the robot's URDF text.
        prefix: prepended to every link and joint name of the robot.
        parent: link it is fixed to (a segment or a link of an earlier mount, prefixed).
        pose: placement of the robot's root link in ``parent``.
        remove_links: links of the robot (unprefixed) removed with their subtrees.
        name: name of the fixed mount joint (default ``<prefix>mount``).
    """

    urdf_text: str
    prefix: str
    parent: str
    pose: Pose
    remove_links: Tuple[str, ...] = ()
    name: Optional[str] = None


@dataclass(frozen=True)
class ExtraFrame:
    """A named frame (massless link + fixed joint) on an existing link, e.g. a tool tip."""

    name: str
    parent: str
    pose: Pose


@dataclass(frozen=True)
class BaseSpec:
    """The elastic chain: ``world --origin--> segment joints ... --> mounts``.

    Attributes:
        root: name of the world link.
        origin: pose of the first segment's joint in the world (a fixed pedestal).
        origin_link: name of the link at ``origin`` (``None``: the first joint hangs from
            ``root`` directly with ``origin`` as its placement).
        segments: the chain, bottom up.
    """

    root: str
    origin: Pose
    origin_link: Optional[str]
    segments: Tuple[Segment, ...]

    @property
    def elastic_dofs(self) -> Tuple[str, ...]:
        return tuple(n for s in self.segments if not s.joint.actuated for n in s.joint.dof_names)

    @property
    def actuated_dofs(self) -> Tuple[str, ...]:
        return tuple(n for s in self.segments if s.joint.actuated for n in s.joint.dof_names)

    @property
    def stiffness(self) -> np.ndarray:
        """Diagonal ``K_f`` of the elastic DoFs, in chain order."""
        return np.array([k for s in self.segments if not s.joint.actuated and s.joint.type != "fixed"
                         for k in s.joint.stiffness], dtype=float)

    @property
    def damping(self) -> np.ndarray:
        return np.array([b for s in self.segments if not s.joint.actuated and s.joint.type != "fixed"
                         for b in s.joint.damping], dtype=float)


def inertia_problem(mass: float, inertia: np.ndarray) -> Optional[str]:
    """Why ``(mass, inertia)`` is not a physical rigid body, or ``None``.

    Needs ``mass >= 0``; for ``mass > 0`` a symmetric positive definite inertia whose
    principal moments satisfy the triangle inequality ``I_1 + I_2 >= I_3`` (1e-9 relative).
    """
    if not mass >= 0:
        return f"mass must be >= 0, got {mass}"
    I = np.asarray(inertia, dtype=float)
    if not np.allclose(I, I.T, atol=1e-12):
        return "inertia must be symmetric"
    if mass == 0 and not np.any(I):
        return None
    eig = np.linalg.eigvalsh(I)
    if eig[0] <= 0:
        return f"inertia must be positive definite (eigenvalues {np.round(eig, 9).tolist()})"
    if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
        return f"inertia violates the triangle inequality (principal moments {np.round(eig, 9).tolist()})"
    if mass == 0:
        return "a massless segment must have zero inertia"
    return None
