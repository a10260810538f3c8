"""SO(3) helpers on pinocchio's Lie-group functions (the one place outside :mod:`.model`
where the pure modules call pinocchio: the rotation error of the tool pose and its
Jacobian, and the task file's orientation forms)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def rotation_error(R_desired: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``log3(R_d^T R)`` [rad]: the rotation vector from the desired to the actual frame."""
    return pin.log3(R_desired.T @ R)


def rotation_error_jacobian(R_desired: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``d log3(R_d^T R) / d omega`` for a world-frame angular velocity ``omega``:
    ``Jlog3(R_d^T R) R^T`` (3x3)."""
    return pin.Jlog3(R_desired.T @ R) @ R.T


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix of roll-pitch-yaw angles [rad] (``R = Rz(yaw) Ry(pitch) Rx(roll)``)."""
    return pin.rpy.rpyToMatrix(roll, pitch, yaw)


def quaternion_to_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Rotation matrix of a unit quaternion given as ``[x, y, z, w]``."""
    return pin.Quaternion(w, x, y, z).toRotationMatrix()
