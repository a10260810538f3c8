"""Forward dynamics of the 28-DoF mast telerobot (thesis eq. 2.1) with mast springs and dampers.

    M(q) qddot + C(q, qdot) qdot + g(q) + S_f (B_f qdot_f + K_f q_f) = S_a tau_a + sum_i J_i^T f_i

``f_i`` are external forces on the robot (world frame, at a frame origin) [N]. Two integrators,
step ``dt`` [s]:

* ``"implicit"`` (default, for 1 kHz closed loop): the mast spring/damper is taken at the new
  velocity (linearly implicit Euler), ``(M + dt B_f + dt^2 K_f) v+ = M v + dt (S_a tau_a + J^T f
  - C qdot - g - K_f q_f)``, ``q+ = q + dt v+``. Stable for the stiff, stiffness-proportionally
  damped upper mast modes (up to 160 Hz, damping ratio up to 2), which explicit Euler is not.
* ``"symplectic"``: semi-implicit (symplectic) Euler on pinocchio's ABA, ``v+ = v + dt
  ABA(q, v, tau)``, ``q+ = q + dt v+``: its energy error stays bounded and O(dt) (the energy test).

All joints are revolute or prismatic (``nq == nv``), so ``pin.integrate`` is ``q + dt v``. The
loop, both velocity rules, the ``J^T f`` of the pushes and the recorder are the simulation core's
(:mod:`wrenchplan.sim`); this module states what a step loads (``M``, ``h``, pushes, control).
The controller is called at every step as ``controller(t, q, v, M, nle, ready) -> tau_a`` (order
of ``robot.act``) with ``M`` and ``nle = C qdot + g`` at ``(q, v)``; ``ready=True`` says that
``robot.data`` holds ``computeAllTerms(q, v)`` and the frame placements (so the controller need
not recompute kinematics).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from ..errors import InputError, NumericalError
from ..sim.integrator import implicit_velocity, integrate, semi_implicit_velocity
from ..sim.robot import Dynamics
from ..sim.series import TimeSeries
from .robot import MastRobot

Controller = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
Disturbance = Callable[[float], Sequence[Tuple[int, np.ndarray]]]
INTEGRATORS = ("implicit", "symplectic")


@dataclass(frozen=True)
class MastSimulation:
    """Recorded time series (every ``record_every`` steps): ``t`` (N,) [s], ``q``/``v`` (N, n),
    ``tau_a`` (N, n_a) [N m, N], ``x_s`` (N, 2) [m], ``frames``: {name: (N, 3) positions} [m]."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau_a: np.ndarray
    x_s: np.ndarray
    frames: Dict[str, np.ndarray] = field(default_factory=dict)
    wall_time: float = 0.0     # [s] of the integration loop
    cpu_time: float = 0.0      # process CPU time of the loop [s] (less sensitive to machine load)


def simulate(
    robot: MastRobot,
    q0: np.ndarray,
    v0: np.ndarray,
    controller: Optional[Controller],
    duration: float,
    dt: float = 1e-3,
    disturbance: Optional[Disturbance] = None,
    integrator: str = "implicit",
    damping: bool = True,
    record_every: int = 1,
    frames: Sequence[str] = (),
) -> MastSimulation:
    """Integrate eq. (2.1) for ``duration`` [s]; ``controller=None`` means ``tau_a = 0``."""
    import time

    if integrator not in INTEGRATORS:
        raise InputError(f"unknown integrator '{integrator}'", key="integrator", choices=INTEGRATORS)
    if dt <= 0 or duration <= 0:
        raise InputError("dt and duration must be > 0", key="dt")
    dyn = Dynamics(robot.model, robot.data)
    n, act = robot.nv, robot.act
    K = robot.Kf
    B = robot.Bf if damping else np.zeros_like(robot.Bf)
    frame_ids = {name: robot.rm.frame_id(name, "frames") for name in frames}
    steps = int(round(duration / dt))
    rec = TimeSeries(("t", "q", "v", "tau_a"))
    state = {"tau_a": np.zeros(len(act))}
    stiff = dt * B + dt * dt * K          # implicit spring/damper terms (mast block only)
    implicit = integrator == "implicit"

    def load(k, t, q, v):
        M = nle = None
        if controller is not None or implicit:
            M, nle = dyn.all_terms(q, v)      # M, nle, g, joint Jacobians, placements
        # the disturbance before the controller: a controller may leave robot.data at another
        # state (e.g. the IMU estimate of ObservedController), the push acts at the true one
        tau_d = dyn.generalized_force(q, disturbance(t), ready=M is not None) if disturbance is not None else 0.0
        if controller is not None:
            state["tau_a"] = np.asarray(controller(t, q, v, M, nle, True), dtype=float)
        tau = np.zeros(n)
        tau[act] = state["tau_a"]
        tau += tau_d
        return tau, M, nle

    def sample(k, t, q, v):
        rec.add(t=t, q=q.copy(), v=v.copy(), tau_a=state["tau_a"].copy())

    def velocity(q, v, inputs):
        tau, M, nle = inputs
        if implicit:
            return implicit_velocity(M, stiff, v, tau - nle - K @ q, dt)
        return semi_implicit_velocity(v, dyn.aba(q, v, tau - K @ q - B @ v), dt)

    def check(k, t, q, v):
        if not np.all(np.isfinite(v)):
            raise NumericalError(f"simulation diverged at t = {t:.3f} s")

    start, cpu = time.perf_counter(), time.process_time()
    integrate(q0, v0, dt, steps, load, velocity, sample, record_every, final_sample=True, after=check)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    arr = rec.arrays()
    Q = arr["q"]
    pos = dyn.frame_positions(Q, [robot.stage_end, *frame_ids.values()])
    return MastSimulation(
        t=arr["t"], q=Q, v=arr["v"], tau_a=arr["tau_a"], x_s=pos[:, 0, :2].copy(),
        frames={name: pos[:, 1 + j].copy() for j, name in enumerate(frame_ids)}, wall_time=wall, cpu_time=cpu,
    )
