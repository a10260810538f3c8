"""Mast excitation data for the POD (thesis Sec. 2.2.2): arm/stage motions and pushes.

The thesis records the mast while the robot performs motions "emulating the target task
operation". Here the whole robot (pinocchio model, any number of flexible and actuated
joints) is simulated with

* the mast springs/dampers ``tau_f = -K_f q_f - B_f qdot_f`` (2.1, ``q_f^0 = 0``);
* every actuated joint driven by a PD about a moving reference plus gravity compensation,
  ``tau_a = K_p (q_a^ref - q_a) + K_d (qdot_a^ref - qdot_a) + g_a(q)``, the reference a sum of
  ``n_sines`` seeded sinusoids per joint (arm motions, stage motions);
* seeded horizontal push pulses (rectangular in time) on the named frames (end effectors).

Integration: linearly implicit Euler at step ``dt`` [s]: the spring/damper/PD terms are taken
implicitly, ``(M + dt B + dt^2 K) dv = dt (tau(q, v) - h(q, v))``, ``q <- q + dt (v + dv)``,
which stays stable with the stiff mast (modes up to ~160 Hz) at 1 kHz (the loop and the step
rule are the simulation core's, :mod:`wrenchplan.sim`). Deterministic for a given seed.
Returns snapshots of ``q`` and ``v`` every ``sample_every`` steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence, Tuple, Union

import numpy as np
import pinocchio as pin

from ..errors import InputError
from ..sim.integrator import implicit_increment, integrate
from ..sim.robot import Dynamics
from ..sim.series import TimeSeries


@dataclass(frozen=True)
class ExcitationSpec:
    """Parameters of the emulated task excitation.

    Attributes:
        duration: simulated time [s]; settle: initial time discarded [s].
        dt: integration step [s]; sample_every: steps per snapshot.
        amplitude: reference amplitude per actuated joint (scalar or per joint) [rad or m].
        freq_range: sinusoid frequency range [Hz]; n_sines: sinusoids per joint.
        push_frames: frames that are pushed; push_force: force range [N];
        push_duration: pulse duration range [s]; push_interval: mean gap between pushes [s].
        bandwidth: PD closed-loop natural frequency of the actuated joints [Hz].
        seed: random seed.
    """

    duration: float = 60.0
    settle: float = 2.0
    dt: float = 1e-3
    sample_every: int = 10
    amplitude: Union[float, Tuple[float, ...]] = 0.15
    freq_range: Tuple[float, float] = (0.1, 1.5)
    n_sines: int = 3
    push_frames: Tuple[str, ...] = ()
    push_force: Tuple[float, float] = (20.0, 80.0)
    push_duration: Tuple[float, float] = (0.1, 0.4)
    push_interval: float = 1.5
    bandwidth: float = 4.0
    seed: int = 0


@dataclass(frozen=True)
class ExcitationData:
    """Snapshots ``t (N,)`` [s], ``q (N, n)``, ``v (N, n)`` of the simulated robot."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray


def _reference(spec: ExcitationSpec, q_a0: np.ndarray, lower, upper, rng):
    n_a = len(q_a0)
    amp = np.broadcast_to(np.asarray(spec.amplitude, dtype=float), (n_a,))
    f = rng.uniform(*spec.freq_range, size=(n_a, spec.n_sines))
    phase = rng.uniform(0, 2 * np.pi, size=(n_a, spec.n_sines))
    a = (amp[:, None] / spec.n_sines) * rng.uniform(0.5, 1.5, size=(n_a, spec.n_sines))
    w = 2 * np.pi * f
    # keep the reference inside the limits: centre clipped by the amplitude
    centre = np.clip(q_a0, lower + a.sum(1), upper - a.sum(1))
    centre = np.where(lower + a.sum(1) > upper - a.sum(1), 0.5 * (lower + upper), centre)
    ramp_t = 1.0

    def ref(t):
        s = min(1.0, t / ramp_t) if ramp_t > 0 else 1.0
        ds = (1.0 / ramp_t) if t < ramp_t else 0.0
        sin = np.sin(w * t + phase) - np.sin(phase)
        cos = w * np.cos(w * t + phase)
        x = centre + s * (a * sin).sum(1) + (1 - s) * (q_a0 - centre)
        xd = s * (a * cos).sum(1) + ds * ((a * sin).sum(1) - (q_a0 - centre))
        return x, xd

    return ref


def _pushes(spec: ExcitationSpec, rng):
    """List of (t_start, t_end, frame index in push_frames, force (3,))."""
    out, t = [], spec.settle * 0.5
    while spec.push_frames and t < spec.duration:
        t += rng.exponential(spec.push_interval)
        dur = rng.uniform(*spec.push_duration)
        ang = rng.uniform(0, 2 * np.pi)
        mag = rng.uniform(*spec.push_force)
        k = int(rng.integers(len(spec.push_frames)))
        out.append((t, t + dur, k, mag * np.array([np.cos(ang), np.sin(ang), 0.0])))
        t += dur
    return out


def simulate_excitation(
    model: pin.Model,
    flex_idx: Sequence[int],
    act_idx: Sequence[int],
    K_f: np.ndarray,
    B_f: np.ndarray,
    q0: np.ndarray,
    spec: ExcitationSpec,
) -> ExcitationData:
    """Simulate the excitation of :class:`ExcitationSpec` from rest at ``q0``.

    Args:
        model: pinocchio model (``nq == nv``, revolute/prismatic joints).
        flex_idx, act_idx: velocity indices of the mast and actuated joints.
        K_f, B_f: mast stiffness [N m/rad] and damping [N m s/rad], ``(n_f, n_f)``.
        q0: initial configuration (mast at its static equilibrium for a quiet start).
    """
    if model.nq != model.nv:
        raise InputError("excitation needs nq == nv (revolute/prismatic joints)", key="urdf")
    if spec.dt <= 0 or spec.duration <= spec.settle or spec.sample_every < 1:
        raise InputError("need dt > 0, duration > settle, sample_every >= 1", key="excitation")
    dyn = Dynamics(model)
    f, a = np.asarray(flex_idx, int), np.asarray(act_idx, int)
    n = model.nv
    rng = np.random.default_rng(spec.seed)
    q0 = np.array(q0, dtype=float)
    lower = np.asarray(model.lowerPositionLimit)[a]
    upper = np.asarray(model.upperPositionLimit)[a]
    ref = _reference(spec, q0[a], lower, upper, rng)
    pushes = _pushes(spec, rng)
    push_ids = [model.getFrameId(name) for name in spec.push_frames]
    for name, fid in zip(spec.push_frames, push_ids):
        if fid >= model.nframes:
            raise InputError(f"unknown frame '{name}'", key="push_frames")
    inertia = np.diag(dyn.mass_matrix(q0))[a]
    wc = 2 * np.pi * spec.bandwidth
    Kp, Kd = inertia * wc**2, 2.0 * inertia * wc
    K = np.zeros((n, n))
    B = np.zeros((n, n))
    K[np.ix_(f, f)], B[np.ix_(f, f)] = K_f, B_f
    K[a, a], B[a, a] = Kp, Kd
    dt = spec.dt
    n_steps = int(round(spec.duration / dt))
    first = int(round(spec.settle / dt))
    rec = TimeSeries(("t", "q", "v"))
    p_idx = [0]

    def load(step, t, q, v):
        """Mast spring/damper, PD + gravity compensation about the reference, the current push."""
        x_ref, xd_ref = ref(t)
        M = dyn.mass_matrix(q)
        h = dyn.nonlinear_effects(q, v)
        g = dyn.gravity(q)
        tau = np.zeros(n)
        tau[f] = -K_f @ q[f] - B_f @ v[f]
        tau[a] = Kp * (x_ref - q[a]) + Kd * (xd_ref - v[a]) + g[a]
        while p_idx[0] < len(pushes) and pushes[p_idx[0]][1] < t:
            p_idx[0] += 1
        if p_idx[0] < len(pushes) and pushes[p_idx[0]][0] <= t:
            _, _, k, force = pushes[p_idx[0]]
            tau += dyn.frame_jacobian(q, push_ids[k])[:3].T @ force
        return tau, M, h

    def velocity(q, v, inputs):
        tau, M, h = inputs
        return implicit_increment(M, B, K, v, tau - h, dt)

    def snapshot(step, t, q, v):
        if step >= first and (step - first) % spec.sample_every == 0:
            rec.add(t=t + dt, q=q.copy(), v=v.copy())

    integrate(q0, np.zeros(n), dt, n_steps, load, velocity, after=snapshot)
    arr = rec.arrays()
    out = [arr[k] for k in ("t", "q", "v")]
    for x in out:
        x.setflags(write=False)
    return ExcitationData(*out)
