"""Robot specification: which URDF, which joints are elastic, which frames carry the contacts."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Tuple

import numpy as np


@dataclass(frozen=True)
class RobotSpec:
    """What wrenchplan needs to know about a robot beyond its URDF.

    Attributes:
        name: short name of the robot.
        urdf: absolute path of the URDF.
        package_dirs: folders that resolve ``package://`` mesh URIs.
        flexible_joints: names of the un-actuated elastic joints ``q_f`` (METHOD.md).
        K_f: base stiffness, shape ``(n_f, n_f)``, in [N m/rad] or [N/m].
        B_f: base damping, shape ``(n_f, n_f)``, in [N m s/rad] or [N s/m].
        actuated_joints: names of the actuated joints ``q_a`` in the order of ``tau_a``.
        support_frame: frame ``c`` of the support hand.
        task_frame: frame ``e`` of the task tool.
        torque_limits: overrides ``{joint: (min, max)}`` in [N m]; default is +/- URDF effort.
        position_limits: overrides ``{joint: (lower, upper)}`` in [rad] or [m].
        K_a_min_per_tau_lim: lower bound of diagonal ``K_a`` per unit of ``tau_lim``.
        K_a_max_per_tau_lim: upper bound of diagonal ``K_a`` per unit of ``tau_lim``.
        source: the spec file, for error messages.
    """

    name: str
    urdf: Path
    package_dirs: Tuple[Path, ...]
    flexible_joints: Tuple[str, ...]
    K_f: np.ndarray
    B_f: np.ndarray
    actuated_joints: Tuple[str, ...]
    support_frame: str
    task_frame: str
    torque_limits: Mapping[str, Tuple[float, float]] = field(default_factory=dict)
    position_limits: Mapping[str, Tuple[float, float]] = field(default_factory=dict)
    K_a_min_per_tau_lim: float = 1.0
    K_a_max_per_tau_lim: float = 12.0
    source: str = "<robot spec>"

    def __post_init__(self) -> None:
        for name in ("K_f", "B_f"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
