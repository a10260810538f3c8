"""Fast, sound infeasibility: a torque bound that holds for every configuration and ``K_a``.

When the task prescribes the tool orientation, the body of the tool's parent joint ``j``
(whose subtree holds no other joint and not the support hand) has a pose fixed by the task
in *every* configuration that reaches it, and the tool held by the wrench feedback
(``J_e dq = 0`` on all six rows) keeps it fixed under every load. The joint's torque is then
the moment, about its axis, of that body's weight and of the tool wrench::

    tau_j(w) = g_j + [a x (p_e - p_j)]^T f + a^T m          (row j of (E), J_c has no column j)

(``a``, ``p_j``: the joint's world axis and origin; ``p_e``: the tool point; ``w = [f; m]``
applied by the robot, docs/method.md), whatever ``q`` and ``K_a`` are: the vertex response
``B_tau`` of :mod:`wrenchplan.statics.stiffness` has exactly this row. If a vertex of ``W_e^d``
violates that joint's limits with the torque margin and the wrench ball (3.22), no plan
exists, and the solve can say so at once, naming the joint (:func:`tool_joint_bound`).
With a 3-row task (tool orientation free under load) only the nominal wrench is bound.
Not in the thesis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..model import RobotModel
from ..spec.task_spec import TaskSpec

_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class Infeasibility:
    """Why a task has no plan.

    Attributes:
        kind: ``"tool-joint bound"`` (sound, holds for every configuration and ``K_a``) or
            ``"search"`` (the best state found: its binding slack at the best ``K_a``).
        message: one sentence for people.
        joint: the binding joint (or contact constraint) name.
        vertex: index of the binding vertex of ``W_e^d``.
        slack: the binding slack (< 0), in ``unit``.
        unit: ``"N m"`` or ``"N"``.
    """

    kind: str
    message: str
    joint: Optional[str]
    vertex: Optional[int]
    slack: float
    unit: str

    def as_dict(self) -> dict:
        """JSON-ready form (for ``solution.json``)."""
        return {"kind": self.kind, "message": self.message, "joint": self.joint, "vertex": self.vertex,
                "slack": float(self.slack), "unit": self.unit}


@dataclass(frozen=True)
class ToolJointBound:
    """The torque of the tool's parent joint at every vertex, fixed by the task.

    Attributes:
        joint: the joint's name.
        tau: ``(N,)`` torque at each vertex of ``W_e^d`` [N m] (rows: ``all_vertices``).
        slacks: ``(N, 2)`` upper and lower slacks with margin and ball [N m].
        all_vertices: whether every vertex is bound (6-row task) or only the nominal.
    """

    joint: str
    tau: np.ndarray
    slacks: np.ndarray
    all_vertices: bool

    @property
    def min_slack(self) -> float:
        return float(self.slacks.min())

    def infeasibility(self) -> Optional[Infeasibility]:
        """The reason when a slack is negative, else ``None``."""
        if self.min_slack >= 0.0:
            return None
        i, side = np.unravel_index(int(np.argmin(self.slacks)), self.slacks.shape)
        which = "vertex %d of W_e^d" % i if self.all_vertices else "the nominal wrench"
        msg = (f"{self.joint} must hold {self.tau[i]:.3g} N m at {which} in every configuration and for every "
               f"K_a (its body is fixed by the prescribed tool pose): {-self.slacks[i, side]:.3g} N m beyond its "
               f"{'upper' if side == 0 else 'lower'} limit with the torque margin and the wrench ball")
        return Infeasibility("tool-joint bound", msg, self.joint, int(i) if self.all_vertices else None,
                             float(self.slacks[i, side]), "N m")


def tool_joint_bound(model: RobotModel, task: TaskSpec) -> Optional[ToolJointBound]:
    """The bound of the module docstring, or ``None`` where it does not apply (orientation
    free, the parent joint flexible, not a revolute X/Y/Z joint, or its subtree holding
    another joint or the support frame)."""
    if task.orientation is None:
        return None
    m = model.model
    frame = m.frames[model.task_frame]
    j = frame.parentJoint
    shortname = m.joints[j].shortname()
    act = [k for k, name in enumerate(model.spec.actuated_joints) if m.getJointId(name) == j]
    if (shortname not in _AXES or not act or list(m.subtrees[j]) != [j]
            or m.frames[model.support_frame].parentJoint == j):
        return None
    k = act[0]
    R_e, p_e = np.asarray(task.orientation, dtype=float), np.asarray(task.position, dtype=float)
    R_j = R_e @ frame.placement.rotation.T          # oMj = oMe * jMe^-1
    p_j = p_e - R_j @ frame.placement.translation
    a = R_j @ np.array(_AXES[shortname])
    inertia = m.inertias[j]
    com = R_j @ inertia.lever + p_j
    # pinocchio's g(q): the torque that holds the body against gravity
    g_j = -a @ np.cross(com - p_j, inertia.mass * np.array(m.gravity.linear))
    column = np.concatenate([np.cross(a, p_e - p_j), a])[: task.task_rows]
    all_vertices = task.task_rows == 6
    W = task.wrench_set.vertices if all_vertices else task.wrench_set.nominal[None, :]
    tau = g_j + W @ column
    mg = task.margins
    ball = mg.wrench_ball * float(np.linalg.norm(column)) if all_vertices else 0.0
    upper = model.tau_max[k] - mg.torque - tau - ball
    lower = tau - (model.tau_min[k] + mg.torque) - ball
    return ToolJointBound(model.spec.actuated_joints[k], tau, np.stack([upper, lower], axis=1), all_vertices)
