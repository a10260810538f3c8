"""The fixed-step integrator of every simulation in wrenchplan (verify, simulate, modes).

One step of size ``dt`` [s] from ``(q_k, qdot_k)`` at ``t_k = k dt``:

1. ``inputs = load(k, t_k, q_k, qdot_k)``: the model evaluated once at the step's start —
   kinematics, contact and support springs, disturbances, the control (zero-order hold, as
   a controller at ``1/dt`` would);
2. ``sample(k, t_k, q_k, qdot_k)`` every ``record_every`` steps (the time series); it may
   stop the run by returning ``False`` (a diverged state);
3. the velocity rule ``qdot_{k+1} = velocity(q_k, qdot_k, inputs)``, then
   ``q_{k+1} = q_k + dt qdot_{k+1}`` (all joints revolute or prismatic: ``nq == nv``);
4. ``after(k, t_k, q_{k+1}, qdot_{k+1})`` (a check or a sample of the new state).

Velocity rules (thesis eq. 2.1 / docs/method.md, ``M qddot + h = tau``):

* :func:`semi_implicit_velocity` — semi-implicit (symplectic) Euler on ABA,
  ``qdot+ = qdot + dt qddot(q, qdot, tau)``: with ``q+ = q + dt qdot+`` its energy error
  of a conservative system stays bounded, an oscillation of order ``dt`` (no drift);
* :func:`implicit_velocity` — linearly implicit Euler of a stiff spring-damper ``(K, B)``,
  the spring and damper taken at the new velocity:
  ``(M + dt B + dt^2 K) qdot+ = M qdot + dt (tau - h - K q)``;
* :func:`implicit_increment` — the same scheme written for the increment with the spring,
  damper and PD terms inside ``tau``: ``(M + dt B + dt^2 K) dqdot = dt (tau - h)``,
  ``qdot+ = qdot + dqdot`` (the excitation of :mod:`wrenchplan.mast.excitation`). The two
  forms are not the same rounding, so each caller keeps its own.

Both implicit forms are stable for the stiff, stiffness-proportionally damped upper mast
modes (up to 160 Hz) at 1 kHz, which explicit Euler is not.
"""

from __future__ import annotations

from typing import Any, Callable, Optional

import numpy as np

from .robot import spd_solve

Load = Callable[[int, float, np.ndarray, np.ndarray], Any]
Sample = Callable[[int, float, np.ndarray, np.ndarray], Optional[bool]]
Velocity = Callable[[np.ndarray, np.ndarray, Any], np.ndarray]
After = Callable[[int, float, np.ndarray, np.ndarray], None]


def semi_implicit_velocity(v: np.ndarray, a: np.ndarray, dt: float) -> np.ndarray:
    """``qdot + dt qddot`` (the velocity half of symplectic Euler)."""
    return v + dt * a


def implicit_velocity(M: np.ndarray, stiff: np.ndarray, v: np.ndarray, rhs: np.ndarray, dt: float) -> np.ndarray:
    """``(M + stiff)^-1 (M qdot + dt rhs)`` with ``stiff = dt B + dt^2 K`` and ``rhs = tau - h - K q``."""
    return spd_solve(M + stiff, M @ v + dt * rhs)


def implicit_increment(M: np.ndarray, B: np.ndarray, K: np.ndarray, v: np.ndarray, rhs: np.ndarray,
                       dt: float) -> np.ndarray:
    """``qdot + (M + dt B + dt^2 K)^-1 dt rhs`` with ``rhs = tau - h`` (spring and damper in ``tau``)."""
    return v + np.linalg.solve(M + dt * B + dt * dt * K, dt * rhs)


def integrate(q0: np.ndarray, v0: np.ndarray, dt: float, steps: int, load: Load, velocity: Velocity,
              sample: Optional[Sample] = None, record_every: int = 1, final_sample: bool = False,
              after: Optional[After] = None) -> int:
    """Run ``steps`` steps from ``(q0, v0)`` (see the module docstring); returns the number of
    steps taken (fewer when ``sample`` stopped the run).

    ``final_sample``: also load and sample the state after the last step (``t = steps dt``).
    """
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    for k in range(steps + 1 if final_sample else steps):
        t = k * dt
        inputs = load(k, t, q, v)
        if sample is not None and k % record_every == 0 and sample(k, t, q, v) is False:
            return k
        if k == steps:
            break
        v = velocity(q, v, inputs)
        q = q + dt * v
        if after is not None:
            after(k, t, q, v)
    return steps
