"""Why no IK seed reached its targets (issue 21): an "unreachable" that names its cause.

The PMI IK (3.38) of :mod:`.ik` pulls the tool and the support hand to their targets while
the joint-limit box clips the motion and, with a collision model, a repulsion keeps bodies
``clearance`` apart. When every seed fails, the best run is taken apart by removing one
constraint class at a time, starting from its configuration:

1. **collision**: the same IK without the repulsion. If it converges, the bodies that the
   repulsion kept apart are the cause: the pairs closer than the clearance in that pose, with
   their distances, the body of which link, and what to change (a tool frame further out along
   its z, an obstacle, a designed self-overlap to declare in ``collision.disabled_pairs``).
2. **joint limit**: the same IK with the actuated joints' limits widened by 2 pi. If it
   converges, the joints that leave their range are the cause (by how much).
3. **reach**: otherwise the target lies outside the arm's kinematic reach: how far the arm
   gets, the target's distance from the arm's first joint against the reach sampled over the
   joint box; a target far outside (10x) whose value / 1000 lies within reach is probably in mm.

Each cause names the file and the key really at fault. The extra IK runs are capped at
:data:`STEPS` steps each (the stall rule of :mod:`.ik` stops hopeless ones earlier).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence, Tuple

import numpy as np

from .ik import IKResult, IKTarget, solve_pmi_ik
from ..model import joint_path

CAUSES = ("collision", "joint-limit", "reach", "orientation", "units")
STEPS = 1500  # [steps] per diagnostic IK run
SAMPLES = 256  # configurations sampled for the reach radius
WIDEN = 2.0 * np.pi  # [rad] (or m for prismatic joints) added to each side of an actuated joint's range


@dataclass(frozen=True)
class Cause:
    """One reason a target is out of reach.

    Attributes:
        kind: one of :data:`CAUSES`.
        file, key: the input file and the key really at fault.
        message: one sentence with the numbers and what to change.
        numbers: the same numbers, machine-readable (SI units: m, rad).
    """

    kind: str
    file: str
    key: str
    message: str
    numbers: Mapping = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "file": self.file, "key": self.key, "message": self.message,
                "numbers": dict(self.numbers)}


@dataclass(frozen=True)
class Diagnosis:
    """The diagnosed failure of the IK: the worst target of the best seed and its causes.

    Attributes:
        target: ``"task"``, ``"task rotation"``, ``"support"`` (the largest error of the best run).
        error: that error [m] or [rad]; ``errors``: every target's error of the best run.
        seeds: IK seeds tried.
        best: the best run's configuration; ``unblocked``: the configuration that reached the
            targets once the blocking constraint was lifted (``None`` for a reach cause).
        causes: most important first; ``seconds``: the diagnosis's own time.
    """

    target: str
    error: float
    errors: Mapping
    seeds: int
    best: np.ndarray
    unblocked: Optional[np.ndarray]
    causes: Tuple[Cause, ...]
    seconds: float

    @property
    def unit(self) -> str:
        return "rad" if "rotation" in self.target else "m"

    @property
    def what(self) -> str:
        return "support hand" if self.target.startswith("support") else "tool"

    def headline(self) -> str:
        """One line: what cannot reach, the best error, the first cause."""
        head = (f"the {self.what} cannot reach its target: best error {self.error:.4f} {self.unit} after "
                f"{self.seeds} IK seeds")
        return head + (f"; {self.causes[0].message}" if self.causes else "")

    def to_dict(self) -> dict:
        return {"target": self.target, "what": self.what, "error": self.error, "unit": self.unit,
                "errors": dict(self.errors),
                "seeds": self.seeds, "q_best": self.best.tolist(),
                "q_unblocked": None if self.unblocked is None else self.unblocked.tolist(),
                "causes": [c.to_dict() for c in self.causes], "seconds": self.seconds}


def errors_text(errors: Mapping) -> str:
    """``{target: error}`` as ``task 0.2441 m, support 1.2e-09 m`` (rotations in rad)."""
    return ", ".join(f"{k} {v:.4g} {'rad' if 'rotation' in k else 'm'}" for k, v in errors.items())


class _Widened:
    """A :class:`~wrenchplan.model.RobotModel` seen with its actuated joints' limits widened."""

    def __init__(self, model) -> None:
        self._model = model
        self.q_lower, self.q_upper = model.q_lower.copy(), model.q_upper.copy()
        self.q_lower[model.act_idx] -= WIDEN
        self.q_upper[model.act_idx] += WIDEN

    def __getattr__(self, name):
        return getattr(self._model, name)


def target_key(task, target: str) -> str:
    """The task-file key of an IK target (``task``, ``task rotation``, ``support``)."""
    if target == "task rotation":
        return "task.orientation"
    if target.startswith("task"):
        return "task.position"
    return "support.contact_point" if task.contact_point is not None else "support.point"


def diagnose(model, task, targets: Sequence[IKTarget], best: IKResult, seeds: int, collision=None) -> Diagnosis:
    """Diagnose why ``best`` (the best of ``seeds`` failed IK runs, with ``collision``'s
    repulsion when given) does not reach ``targets``."""
    t0 = time.perf_counter()
    target = max(best.errors, key=best.errors.get)
    tol = task.solver.pose_tol * 0.1
    steps = min(task.solver.ik_max_steps, STEPS)
    causes: Tuple[Cause, ...] = ()
    unblocked = None
    if collision is not None:
        free = solve_pmi_ik(model, targets, best.q, tol=tol, max_steps=steps)
        if free.success:
            unblocked = free.q
            causes = collision_causes(model, task, collision, free.q, target)
    if not causes:
        wide = solve_pmi_ik(_Widened(model), targets, best.q, tol=tol, max_steps=steps)
        if wide.success:
            unblocked = wide.q
            causes = limit_causes(model, task, wide.q, target)
        if not causes:
            causes = reach_causes(model, task, targets, wide, target)
    return Diagnosis(target, float(best.errors[target]), dict(best.errors), seeds, np.asarray(best.q), unblocked,
                     causes, time.perf_counter() - t0)


def _mm(x: float) -> str:
    return f"{1000.0 * x:.0f} mm"


def _mm_up(x: float) -> str:
    """A lower bound in whole millimetres, rounded up (moving a frame this far is enough)."""
    return f"{int(np.ceil(1000.0 * x - 1e-9))} mm"


HAND_JOINTS = 2  # the moving joints nearest a tool frame whose links count as its hand


def _on_hand(model, link: str, frame: int) -> bool:
    """Is body ``link`` carried by one of the :data:`HAND_JOINTS` moving joints nearest ``frame``
    (the hand and wrist holding the tool)?"""
    m = model.model
    if not m.existFrame(link):
        return False
    return m.frames[m.getFrameId(link)].parentJoint in joint_path(m, m.frames[frame].parentJoint)[:HAND_JOINTS]


def _near(d: float) -> str:
    return f"{_mm(d)} from" if d > 0 else f"{_mm(-d)} into"


def collision_causes(model, task, cm, q: np.ndarray, target: str) -> Tuple[Cause, ...]:
    """The bodies the repulsion kept apart: closer than the clearance at ``q`` (a pose that
    reaches the targets), by the capsules the repulsion acts on. One cause per environment
    body (its closest links named) and per robot-robot pair; the worst three."""
    from ..collision.pairs import CONTACT_KINDS, ROBOT_OBSTACLE, ROBOT_ROBOT, ROBOT_SUPPORT, SUPPORT_TOOL

    c = float(task.margins.clearance)
    d = cm.capsule_distances(q)
    robot = str(model.spec.source)
    groups: dict = {}  # (kind, other body) -> [(distance, link)] in increasing distance
    for k in np.argsort(d, kind="stable"):
        p = cm.pairs[k]
        if d[k] >= (-cm.depth[p.kind] if p.kind in CONTACT_KINDS else c):
            continue
        key = (p.kind, p.name_a + "/" + p.name_b if p.kind == ROBOT_ROBOT else p.name_b)
        if all(link != p.name_a for _, link, _ in groups.get(key, [])):
            groups.setdefault(key, []).append((float(d[k]), p.name_a, int(k)))
    out = []
    for (kind, other), hits in list(groups.items())[:3]:
        dist, link, k = hits[0]
        also = "".join(f", {n} {_near(x)} it" for x, n, _ in hits[1:3])
        nums = {"kind": kind, "body": other, "links": [n for _, n, _ in hits], "distances": [x for x, _, _ in hits],
                "clearance": c}
        if kind == ROBOT_ROBOT:
            a, b = other.split("/")
            d0 = float(cm.capsule_distances(model.neutral())[k])
            if d0 < 0.0:
                out.append(Cause("collision", robot, "collision.disabled_pairs",
                                 f"{a} and {b} overlap by design ({_mm(-d0)} at the neutral configuration too): "
                                 "declare the pair in collision.disabled_pairs or an SRDF", dict(nums, neutral=d0)))
            else:
                out.append(Cause("collision", str(task.source), target_key(task, target),
                                 f"{a} would be {_near(dist)} {b} (clearance {_mm(c)}) in the pose that reaches "
                                 "the target: the robot would hit itself; move the target", nums))
        elif kind in CONTACT_KINDS:  # the tool's own links deeper in its surface than allowed
            support = kind == SUPPORT_TOOL
            frame_key = "support_frame" if support else "task_frame"
            name, allowed = getattr(model.spec, frame_key), float(cm.depth[kind])
            need = -allowed - dist
            out.append(Cause("collision", robot, frame_key,
                             f"{link} (a link of the tool {name}) is {_mm(-dist)} into the "
                             f"{'support body' if support else 'task object'}{also} when {name} touches it "
                             f"(allowed {_mm(allowed)}): the frame lies inside its tool; move {name} out along its "
                             f"z by >= {_mm_up(need)}", dict(nums, offset=need, allowed=allowed)))
        elif kind == ROBOT_OBSTACLE:
            names = [o.name for o in task.environment.obstacles]
            i = names.index(other) if other in names else 0
            out.append(Cause("collision", str(task.source), f"environment[{i}]",
                             f"obstacle '{other}' blocks the way: {link} is {_near(dist)} it{also} (clearance "
                             f"{_mm(c)}) in the pose that reaches the target; move the obstacle or the target", nums))
        else:
            support = kind == ROBOT_SUPPORT
            frame_key = "support_frame" if support else "task_frame"
            frame = model.support_frame if support else model.task_frame
            body = "support body" if support else "task object"
            name = getattr(model.spec, frame_key)
            if _on_hand(model, link, frame):
                need = c - dist
                out.append(Cause("collision", robot, frame_key,
                                 f"{link} is {_near(dist)} the {body}{also} (clearance {_mm(c)}) when {name} touches "
                                 f"it: move the frame {name} out along its z by >= {_mm_up(need)}"
                                 + (", or lower margins.clearance" if dist > 0 else ""), dict(nums, offset=need)))
            else:
                out.append(Cause("collision", str(task.source), "support.point" if support else "task.surface",
                                 f"{link} is {_near(dist)} the {body}{also} (clearance {_mm(c)}) in the pose that "
                                 f"reaches the target: the {body} is in the robot's way; move it or the target", nums))
    return tuple(out)


def limit_causes(model, task, q: np.ndarray, target: str) -> Tuple[Cause, ...]:
    """The actuated joints outside their range at ``q`` (reached with the limits widened)."""
    names = list(model.spec.actuated_joints)
    out = []
    over = []
    for name, i in zip(names, model.act_idx):
        lo, hi = model.q_lower[i], model.q_upper[i]
        if q[i] > hi or q[i] < lo:
            side, lim = ("upper", hi) if q[i] > hi else ("lower", lo)
            over.append((abs(q[i] - lim), name, side, float(lim), float(q[i])))
    unit = "m" if any(model.is_prismatic(n) for _, n, *_ in over) else "rad"
    for excess, name, side, lim, value in sorted(over, reverse=True)[:3]:
        out.append(Cause("joint-limit", str(task.source), target_key(task, target),
                         f"the pose that reaches the target needs {name} at {value:.3f} {unit}, {excess:.3f} {unit} "
                         f"beyond its {side} limit {lim:.3f} {unit}: move the target or the robot's position_limits",
                         {"joint": name, "value": value, "limit": lim, "side": side, "excess": float(excess)}))
    return tuple(out)


def _joint_frame(model, joint: int) -> int:
    """The frame of joint ``joint`` (its origin is the joint's)."""
    return model.model.getFrameId(model.model.names[joint])


def reach_radius(model, frame: int, root: int, samples: int = SAMPLES, seed: int = 0) -> float:
    """Largest distance of ``frame`` from joint ``root`` over ``samples`` configurations drawn
    uniformly in the joint box [m]."""
    rng = np.random.default_rng(seed)
    root_frame = _joint_frame(model, root)
    best = 0.0
    for _ in range(samples):
        q = rng.uniform(model.q_lower, model.q_upper)
        gap = model.placement(q, frame).translation - model.placement(q, root_frame).translation
        best = max(best, float(np.linalg.norm(gap)))
    return best


def _arm_root(model, frame: int) -> int:
    """The first actuated joint on the chain from the root to ``frame``."""
    m = model.model
    act = {int(i) for i in model.act_idx}
    chain = joint_path(m, m.frames[frame].parentJoint)
    for j in reversed(chain):
        if m.joints[j].idx_v in act:
            return j
    return chain[-1] if chain else 0


def reach_causes(model, task, targets: Sequence[IKTarget], wide: IKResult, target: str) -> Tuple[Cause, ...]:
    """The target outside the arm's kinematic reach (the limits widened did not help)."""
    key = target_key(task, target)
    if target == "task rotation":
        return (Cause("orientation", str(task.source), key,
                      f"even without joint limits the tool's orientation stays {wide.errors[target]:.3f} rad "
                      "from task.orientation: the arm cannot turn the tool that way at that position",
                      {"rotation_error": float(wide.errors[target])}),)
    t = next(x for x in targets if target.startswith(x.name))
    goal = np.asarray(t.target(model.placement(wide.q, t.frame).translation), dtype=float)
    root = _arm_root(model, t.frame)
    origin = model.placement(wide.q, _joint_frame(model, root)).translation.copy()
    radius = reach_radius(model, t.frame, root)
    dist = float(np.linalg.norm(goal - origin))
    where = model.model.names[root]
    nums = {"target": goal.tolist(), "arm_root": where, "distance": dist, "reach": radius,
            "error_without_limits": float(wide.errors[target])}
    out = []
    if dist > 10.0 * radius and np.linalg.norm(goal / 1000.0 - origin) <= 1.5 * radius:
        out.append(Cause("units", str(task.source), key,
                         f"{key} {np.round(goal, 4).tolist()} is {dist:.1f} m from {where}, over 10x the arm's "
                         f"reach of {radius:.2f} m: is it in mm? Positions are in metres "
                         f"({np.round(goal / 1000.0, 4).tolist()} m would be within reach)", nums))
    text = (f"the target {np.round(goal, 3).tolist()} m is {dist:.2f} m from {where} (the arm's first joint), "
            f"its reach is about {radius:.2f} m (sampled); even without joint limits it stays "
            f"{wide.errors[target]:.3f} m away: move the target closer")
    out.append(Cause("reach", str(task.source), key, text, nums))
    return tuple(out)
