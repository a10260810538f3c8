"""Read a robot spec YAML (``robots/*.yaml``) into a :class:`~wrenchplan.robot_spec.RobotSpec`."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..robot_spec import RobotSpec
from .schema import Section, load_mapping

KEYS = ("name", "urdf", "package_dirs", "flexible_joints", "K_f", "B_f", "actuated_joints",
        "support_frame", "task_frame", "torque_limits", "position_limits", "K_a_bounds")


def example_robot_data_share() -> Path:
    """``<site-packages>/cmeel.prefix/share`` of the installed example-robot-data."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise InputError("package 'example-robot-data' is not installed") from None
    return Path(str(dist.locate_file("cmeel.prefix/share")))


def _matrix(sec: Section, name: str, n: int) -> np.ndarray:
    """``n`` diagonal values or an ``n x n`` matrix."""
    if n == 0 and not sec.has(name):
        return np.zeros((0, 0))
    arr = sec.array(name)
    if arr.shape == (n,):
        return np.diag(arr)
    if arr.shape == (n, n):
        return arr
    raise sec.error(name, f"must be {n} diagonal values or a {n}x{n} matrix, got shape {arr.shape}")


def _limits(sec: Section, name: str) -> dict:
    out = {}
    table = sec.section(name, {})
    for joint in table.data:
        pair = table.array(str(joint), (2,))
        out[str(joint)] = (float(pair[0]), float(pair[1]))
    return out


def read_robot_spec(path: Path) -> RobotSpec:
    """Parse and validate a robot spec file (URDF path relative to the file)."""
    path = Path(path)
    sec = Section(load_mapping(path), path)
    sec.allow(KEYS)
    urdf = (path.parent / sec.string("urdf")).resolve()
    if not urdf.is_file():
        raise sec.error("urdf", f"URDF file not found: {urdf}")
    pkgs = []
    for entry in sec.strings("package_dirs", []):
        pkgs.append(example_robot_data_share() if entry == "example-robot-data" else (path.parent / entry).resolve())
    flex = sec.strings("flexible_joints", [])
    n_f = len(flex)
    K_f = _matrix(sec, "K_f", n_f)
    B_f = _matrix(sec, "B_f", n_f) if sec.has("B_f") else np.zeros((n_f, n_f))
    bounds = sec.section("K_a_bounds", {})
    bounds.allow(("min_per_tau_lim", "max_per_tau_lim"))
    kmin = bounds.number("min_per_tau_lim", 1.0, positive=True)
    kmax = bounds.number("max_per_tau_lim", 12.0, positive=True)
    if kmax < kmin:
        raise bounds.error("max_per_tau_lim", f"must be >= min_per_tau_lim ({kmin})")
    actuated = sec.strings("actuated_joints", None)
    if actuated is None:
        import pinocchio as pin

        names = list(pin.buildModelFromUrdf(str(urdf)).names)[1:]
        actuated = tuple(n for n in names if n not in flex)
    return RobotSpec(
        name=sec.string("name", path.stem), urdf=urdf, package_dirs=tuple(pkgs),
        flexible_joints=flex, K_f=K_f, B_f=B_f, actuated_joints=actuated,
        support_frame=sec.string("support_frame"), task_frame=sec.string("task_frame"),
        torque_limits=_limits(sec, "torque_limits"), position_limits=_limits(sec, "position_limits"),
        K_a_min_per_tau_lim=kmin, K_a_max_per_tau_lim=kmax, source=str(path),
    )
