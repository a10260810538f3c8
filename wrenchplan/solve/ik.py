"""PMI-style inverse kinematics for the initial guess (thesis 3.38, Sec. 3.5.4).

The robot is simulated as a dissipative multibody pulled by virtual springs: the task frame
to ``xi_e^d``, the support frame to the nearest point of ``X_c`` (re-projected every step),
the base held by ``K_f`` (a posture spring is optional, off by default). The passive midpoint rule
(Kim, Lee, Lee and Lee, IJRR 2017; docs/method.md) advances it::

    (2M/h + D + (h/2) K) v_hat = (2M/h) v_k + f(q_k),   v_k+1 = 2 v_hat - v_k,
    q_k+1 = integrate(q_k, h v_hat)  (clipped to the joint-limit box).

``K = sum_i J_i^T K_i J_i + S_f K_f S_f^T (+ k_p I)`` and ``f`` the spring forces at ``q_k``.
At rest the system minimises ``sum_i |e_i|^2_{K_i}/2 + q_f^T K_f q_f/2``: the cost of (3.38) with ``w = K_i/2``. No gravity acts in this simulation.

Optional repulsion (issue 12, off by default): with ``collision`` (a
:class:`~wrenchplan.collision.CollisionModel`) the potential
``U = k_r/2 sum (d0 - d)_+^2`` over the checked pairs (``d`` the capsule signed distance,
``d0 = clearance``, tool contacts ``-depth``) adds ``f_r = -dU/dq`` to ``f`` and its
Gauss-Newton stiffness ``k_r sum J_d^T J_d`` to ``K``, pushing the bodies apart; the
redundancy lets the arms move away without leaving the targets.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import pinocchio as pin

from ..model import RobotModel


@dataclass(frozen=True)
class IKTarget:
    """A frame pulled to a target.

    Attributes:
        frame: frame id.
        position: target position [m], or a callable ``p -> target`` (nearest surface point).
        rotation: target rotation matrix, or ``None`` for position only.
        name: label used in messages (``"task"``, ``"support"``).
    """

    frame: int
    position: object
    rotation: Optional[np.ndarray] = None
    name: str = ""

    def target(self, p: np.ndarray) -> np.ndarray:
        return self.position(p) if callable(self.position) else self.position


@dataclass(frozen=True)
class IKResult:
    """Outcome of a PMI IK run.

    Attributes:
        q: final configuration.
        success: all target errors below tolerance and the system at rest.
        errors: position (and rotation) error norm of each target, by name [m] / [rad].
        iterations: integration steps taken.
        speed: final joint-speed norm [rad/s].
        clearance_margin: with repulsion, ``min`` of the collision model's clearance rows at
            ``q`` (>= 0: clear by the capsules with the requested clearance) [m]; else ``None``.
        warm: the run started from the solve's warm start (a neighbour's plan in a map).
    """

    q: np.ndarray
    success: bool
    errors: dict
    iterations: int
    speed: float
    clearance_margin: Optional[float] = None
    warm: bool = False

    @property
    def residual(self) -> float:
        return max(self.errors.values()) if self.errors else 0.0


#: a run whose least target error has shrunk by at most STALL_RTOL of itself over the last
#: STALL_STEPS steps, while still above 100 x tol, stops (not in the thesis). Out of reach, the
#: flexible base and the repulsion keep the arm creeping, so "at rest" (speed < 1e-7) came
#: after 1500-4000 steps or never: an unreachable map point took 6 seeds x 4000 steps (6-8 s);
#: the error had levelled off within 200-600 steps (issue 11). Converging runs take 90-150.
STALL_STEPS = 300
STALL_RTOL = 1e-3
#: at rest (besides |v| < REST_SPEED on target), not in the thesis: on target at ON_TARGET_STEPS
#: steps so far, the step speed |v_k+1| over ALTERNATING times the midpoint speed |v_hat| (what
#: is left of |v| is the alternating mode v_k+1 = -v_k that the midpoint rule does not damp at
#: large omega h, not motion), and the configuration moved on average slower than REST_SPEED
#: over the last REST_WINDOW steps. A heavy, stiff flexible base (the 10 m mast: ~100 kg
#: segments at 1e6 N m/rad, 1.5 % damping in this metric, omega h about 5) keeps that mode
#: alive: the mast tasks ran all 4000 steps on target (1.7 s), their |v| at 0.05-0.2 rad/s with
#: |v_hat| 100x smaller; now 700-800. A smoothly converging run (|v_k+1| ~ |v_hat|) stops by
#: |v| < REST_SPEED as before.
ON_TARGET_STEPS = 2
REST_WINDOW = 20
ALTERNATING = 5.0
REST_SPEED = 1e-3


def solve_pmi_ik(
    model: RobotModel,
    targets: list[IKTarget],
    q0: np.ndarray,
    h: float = 0.05,
    k_spring: float = 2.0e3,
    k_rot: float = 50.0,
    k_posture: float = 0.0,
    zeta: float = 3.0,
    tol: float = 1e-5,
    max_steps: int = 4000,
    limit_margin: float = 0.02,
    on_step: Optional[Callable[[int, float], None]] = None,
    collision=None,
    clearance: float = 0.02,
    repulsion_gain: float = 2.0e4,
) -> IKResult:
    """Simulate until at rest; return the configuration, its errors and a success flag.

    Args:
        h: time step [s]. The midpoint rule is unconditionally stable for linear springs.
        k_spring: virtual translational spring stiffness [N/m].
        k_rot: virtual rotational spring stiffness [N m/rad].
        k_posture: weak posture spring towards ``q0`` on every joint [N m/rad].
        zeta: damping as a multiple of the metric: ``D = zeta * (M + I)``, [1/s].
        tol: target error at which the run succeeds [m].
        limit_margin: the joint-limit box is shrunk by this much [rad].
        collision: a collision model with ``repulsion_terms(q, clearance, gain)`` and
            ``clearance_rows(q, clearance)``; ``None`` (default): no repulsion.
        clearance: distance below which bodies repel [m].
        repulsion_gain: ``k_r`` [N/m] (the target springs are ``k_spring``).
    """
    m, d = model.model, model.data
    nv = model.nv
    lo = model.q_lower + limit_margin
    hi = model.q_upper - limit_margin
    q = np.clip(np.array(q0, dtype=float), lo, hi)
    q_post = q.copy()
    v = np.zeros(nv)
    Kf = model.K_f_full()
    errors: dict = {}
    speed = np.inf
    best = [np.inf]  # the least target error so far, after each step
    on_target = 0
    recent = deque(maxlen=REST_WINDOW + 1)  # the last configurations, for the average speed
    for step in range(1, max_steps + 1):
        pin.framesForwardKinematics(m, d, q)
        M = pin.crba(m, d, q)
        M = 0.5 * (M + M.T) + 1e-3 * np.eye(nv)
        K = Kf + k_posture * np.eye(nv)
        f = -Kf @ q - k_posture * (q - q_post)
        errors = {}
        for t in targets:
            J = pin.computeFrameJacobian(m, d, q, t.frame, pin.LOCAL_WORLD_ALIGNED)
            oMf = d.oMf[t.frame]
            e = t.target(oMf.translation) - oMf.translation
            K += k_spring * J[:3].T @ J[:3]
            f += k_spring * J[:3].T @ e
            errors[t.name] = float(np.linalg.norm(e))
            if t.rotation is not None:
                er = pin.log3(t.rotation @ oMf.rotation.T)
                K += k_rot * J[3:].T @ J[3:]
                f += k_rot * J[3:].T @ er
                errors[t.name + " rotation"] = float(np.linalg.norm(er))
        if collision is not None:
            f_r, K_r = collision.repulsion_terms(q, clearance, repulsion_gain)
            f += f_r
            K += K_r
        D = zeta * (M + np.eye(nv))
        A = 2.0 * M / h + D + 0.5 * h * K
        v_hat = np.linalg.solve(A, 2.0 * M @ v / h + f)
        v_new = 2.0 * v_hat - v
        q_new = pin.integrate(m, q, h * v_hat)
        clipped = (q_new < lo) | (q_new > hi)
        q = np.clip(q_new, lo, hi)
        v_new[clipped] = 0.0
        v = v_new
        speed = float(np.linalg.norm(v))
        if on_step is not None and step % 200 == 0:
            on_step(step, max(errors.values()))
        recent.append(q)
        if max(errors.values()) < tol:
            on_target += 1
            if speed < REST_SPEED or (speed > ALTERNATING * np.linalg.norm(v_hat) and on_target >= ON_TARGET_STEPS
                                      and len(recent) > REST_WINDOW
                                      and np.linalg.norm(q - recent[0]) < REST_SPEED * REST_WINDOW * h):
                return IKResult(q, True, errors, step, speed, _margin(collision, q, clearance))
        if speed < 1e-7 and step > 50:
            break  # at rest away from the targets: stuck on a limit or out of reach
        best.append(min(best[-1], max(errors.values())))
        if step > STALL_STEPS and best[-1] > 100.0 * tol and best[-1 - STALL_STEPS] - best[-1] <= STALL_RTOL * best[-1]:
            break  # creeping without getting closer (flexible base, repulsion): out of reach
    return IKResult(q, bool(max(errors.values()) < tol), errors, step, speed, _margin(collision, q, clearance))


def _margin(collision, q: np.ndarray, clearance: float) -> Optional[float]:
    if collision is None:
        return None
    rows = collision.clearance_rows(q, clearance)
    return float(rows.min()) if rows.size else None
