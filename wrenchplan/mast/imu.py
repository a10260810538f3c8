"""What IMUs on the mast segments and the mast-end output see of the mast state (eq. 2.23).

An IMU fixed to mast segment ``k`` measures (after its own attitude filter) the tilt of the
segment, i.e. the world ``x`` and ``y`` components of the rotation vector
``log3(R_k(q) R_k(q_0)^T)`` [rad] (the tilt away from the reference attitude), and with its
gyro the angular rate ``omega_k`` (world ``x``, ``y``) [rad/s]. Both are linear in the mast
state to first order: ``y_k = H_k (q_f - q_f0) + w``, ``omega_k = H_k qdot_f + w_g`` with
``H_k`` the two horizontal rows of the angular part of the ``LOCAL_WORLD_ALIGNED`` frame
Jacobian restricted to the mast columns [rad/rad]. Noise: Gaussian, ``w ~ N(0, s^2 I_2)``.

The output ``psi`` (Sec. 2.3.4) is the horizontal (world x, y) position of the mast end
frame [m]; ``S = d psi / d q_f`` its two translational Jacobian rows [m/rad]. Segment
attitudes and the mast end lie upstream of the stage and arms, so they depend on ``q_f`` only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np
import pinocchio as pin

from ..errors import InputError


@dataclass(frozen=True)
class MastSensing:
    """Linearised IMU and output maps of a mast about ``q0``.

    Attributes:
        segments: candidate segment frame names (one IMU site each).
        H: ``(n_seg, 2, n_f)`` tilt/rate rows per segment [rad/rad].
        S: ``(2, n_f)`` mast-end map [m/rad].
        q0: full reference configuration ``(n,)``; flex_idx: mast velocity indices.
        psi0: mast-end horizontal position at ``q0`` [m].
        tilt_std: IMU tilt noise std [rad]; rate_std: gyro noise std [rad/s].
        end_frame: the mast-end frame name.
    """

    segments: Tuple[str, ...]
    H: np.ndarray
    S: np.ndarray
    q0: np.ndarray
    flex_idx: np.ndarray
    psi0: np.ndarray
    tilt_std: float
    rate_std: float
    end_frame: str

    @property
    def H_list(self) -> list:
        return [self.H[k] for k in range(len(self.segments))]

    def tilt_noise(self) -> list:
        """Per-segment noise covariance ``s^2 I_2`` [rad^2]."""
        return [self.tilt_std**2 * np.eye(2) for _ in self.segments]

    def rate_noise(self) -> list:
        return [self.rate_std**2 * np.eye(2) for _ in self.segments]

    def stacked(self, chosen: Sequence[int]) -> np.ndarray:
        """``H`` of the chosen segments, ``(2 m, n_f)``."""
        return np.vstack([self.H[k] for k in chosen])


def build_mast_sensing(
    model: pin.Model,
    q0: np.ndarray,
    flex_idx: Sequence[int],
    segment_frames: Sequence[str],
    end_frame: str,
    tilt_std: float,
    rate_std: float,
) -> MastSensing:
    """Linearise IMU attitudes and the mast-end position about ``q0``.

    ``q0`` should hold the straight mast (``q_f = 0``, the equilibrium ``q_f^0`` of 2.1): the
    tilts of :func:`measure_mast` are then measured from the vertical, ``y ~ H q_f``.
    """
    data = model.createData()
    f = np.asarray(flex_idx, dtype=int)
    ids = [_frame(model, n, "segments") for n in segment_frames]
    end = _frame(model, end_frame, "end_frame")
    q0 = np.array(q0, dtype=float)
    pin.computeJointJacobians(model, data, q0)
    pin.updateFramePlacements(model, data)
    H = np.array([pin.getFrameJacobian(model, data, i, pin.LOCAL_WORLD_ALIGNED)[3:5][:, f] for i in ids])
    S = np.array(pin.getFrameJacobian(model, data, end, pin.LOCAL_WORLD_ALIGNED)[:2][:, f])
    psi0 = data.oMf[end].translation[:2].copy()
    if tilt_std < 0 or rate_std < 0:
        raise InputError("IMU noise std must be >= 0", key="noise")
    arrays = [np.array(a, dtype=float) for a in (H, S, q0)]
    arrays.append(np.array(f))
    arrays.append(np.array(psi0))
    for a in arrays:
        a.setflags(write=False)
    return MastSensing(tuple(segment_frames), arrays[0], arrays[1], arrays[2], arrays[3], arrays[4],
                       float(tilt_std), float(rate_std), str(end_frame))


def _frame(model: pin.Model, name: str, key: str) -> int:
    if not model.existFrame(name):
        raise InputError(f"frame '{name}' is not in the robot model", key=key)
    return model.getFrameId(name)


class ImuReader:
    """Nonlinear IMU readings of chosen segments from a full robot state (a simulated sensor).

    ``read(q, v)`` returns tilts ``log3(R R0^T)`` x/y per IMU [rad] (``R0`` at ``sensing.q0``) and
    world angular rates x/y [rad/s], plus Gaussian noise of the sensing's std when ``rng`` is given.
    With ``cutoff_hz`` the readings pass a first-order low-pass (``y+ = y + a (y_raw - y)``,
    ``a = 1 - exp(-2 pi f_c dt)``), which assumes one ``read`` per time step ``dt`` [s].
    """

    def __init__(self, model: pin.Model, sensing: MastSensing, chosen: Sequence[int],
                 cutoff_hz: float | None = None, dt: float = 1e-3) -> None:
        self.model, self.data, self.sensing = model, model.createData(), sensing
        if cutoff_hz is not None and not cutoff_hz > 0:
            raise InputError("IMU low-pass cut-off must be > 0 Hz", key="cutoff_hz")
        self.alpha = None if cutoff_hz is None else 1.0 - np.exp(-2 * np.pi * cutoff_hz * dt)
        self._filtered = None
        self.chosen = tuple(int(k) for k in chosen)
        self.ids = [model.getFrameId(sensing.segments[k]) for k in self.chosen]
        self.end = model.getFrameId(sensing.end_frame)
        pin.framesForwardKinematics(model, self.data, np.array(sensing.q0))
        self.R0 = [self.data.oMf[i].rotation.copy() for i in self.ids]

    def read(self, q: np.ndarray, v: np.ndarray, rng: np.random.Generator | None = None) -> tuple:
        m, d = self.model, self.data
        pin.forwardKinematics(m, d, q, v)
        pin.updateFramePlacements(m, d)
        tilt = np.concatenate([pin.log3(d.oMf[i].rotation @ R0.T)[:2] for i, R0 in zip(self.ids, self.R0)])
        rate = np.concatenate([pin.getFrameVelocity(m, d, i, pin.LOCAL_WORLD_ALIGNED).angular[:2]
                               for i in self.ids])
        if rng is not None:
            tilt = tilt + rng.normal(0.0, self.sensing.tilt_std, tilt.shape)
            rate = rate + rng.normal(0.0, self.sensing.rate_std, rate.shape)
        if self.alpha is not None:   # the sensor's first-order low-pass, one call per step dt
            y = np.concatenate([tilt, rate])
            self._filtered = y if self._filtered is None else self._filtered + self.alpha * (y - self._filtered)
            tilt, rate = self._filtered[:len(tilt)].copy(), self._filtered[len(tilt):].copy()
        return tilt, rate

    def mast_end(self) -> np.ndarray:
        """Horizontal mast-end position at the last :meth:`read` [m]."""
        return self.data.oMf[self.end].translation[:2].copy()


def measure_mast(
    model: pin.Model,
    sensing: MastSensing,
    q_f: np.ndarray,
    v_f: np.ndarray,
    chosen: Sequence[int],
    rng: np.random.Generator | None = None,
) -> tuple:
    """Nonlinear IMU readings and true mast-end position for mast snapshots.

    Args:
        q_f, v_f: ``(N, n_f)`` mast angles [rad] and rates [rad/s] (other joints at ``sensing.q0``).
        chosen: segment indices carrying an IMU.
        rng: noise source; ``None`` gives noise-free readings.

    Returns:
        ``(tilt (N, 2m), rate (N, 2m), psi (N, 2))`` [rad, rad/s, m], see :class:`ImuReader`.
    """
    reader = ImuReader(model, sensing, chosen)
    q, f = np.array(sensing.q0), sensing.flex_idx
    q_f, v_f = np.atleast_2d(q_f), np.atleast_2d(v_f)
    tilt, rate, psi = np.zeros((len(q_f), 2 * len(chosen))), np.zeros((len(q_f), 2 * len(chosen))), np.zeros((len(q_f), 2))
    v = np.zeros(model.nv)
    for n in range(len(q_f)):
        q[f], v[f] = q_f[n], v_f[n]
        tilt[n], rate[n] = reader.read(q, v)
        psi[n] = reader.mast_end()
    if rng is not None:
        tilt = tilt + rng.normal(0.0, sensing.tilt_std, tilt.shape)
        rate = rate + rng.normal(0.0, sensing.rate_std, rate.shape)
    return tilt, rate, psi


class ObservedController:
    """Run a controller ``inner(t, q, v, M, nle) -> tau_a`` on the IMU estimate of the mast.

    At every call the true state is read through :class:`ImuReader` (noisy), the mast part of
    ``q``/``v`` is replaced by the observer's estimate (``MastObserver.fill_state``; actuated
    joints keep their encoder values), ``M`` and ``nle`` are recomputed there and ``inner`` is
    called with the estimated state (without ``ready``: the robot's own ``data`` does not hold the
    estimated state). Signature of wrenchplan.mast.simulation's controllers.
    """

    def __init__(self, inner, model: pin.Model, reader: ImuReader, observer, seed: int = 0) -> None:
        if tuple(observer.segments) != reader.chosen:
            raise InputError("observer and IMU reader use different segments", key="imus")
        self.inner, self.model, self.data = inner, model, model.createData()
        self.reader, self.observer = reader, observer
        self.rng = np.random.default_rng(seed)
        self.last_estimate = None

    def __getattr__(self, name):  # the inner controller's attributes (e.g. its x_s reference)
        if name in ("inner", "__setstate__"):
            raise AttributeError(name)
        return getattr(self.inner, name)

    def __call__(self, t, q, v, M, nle, ready=False):
        tilt, rate = self.reader.read(q, v, self.rng)
        qh, vh = self.observer.fill_state(q, v, tilt, rate)
        Mh = pin.crba(self.model, self.data, qh)
        Mh = np.triu(Mh) + np.triu(Mh, 1).T
        nleh = pin.rnea(self.model, self.data, qh, vh, np.zeros(self.model.nv))
        self.last_estimate = (qh, vh)
        return self.inner(t, qh, vh, Mh, nleh)
