"""The robot's collision geometry as the URDF declares it (``<collision>`` elements, through
pinocchio's ``buildGeomFromUrdf`` and coal), loaded once for every collision model of a robot."""

from __future__ import annotations

from typing import List, Tuple

import pinocchio as pin

from ..errors import InputError
from ..native import native_stdout


def _one_line(exc: Exception) -> str:
    """coal's multi-line exception text (``From file: ... message: ...``) as one line: its message."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    if any(ln.startswith("message:") for ln in lines):
        lines = lines[next(i for i, ln in enumerate(lines) if ln.startswith("message:")):]
        lines[0] = lines[0][len("message:"):].strip()
    return "; ".join(ln for ln in lines if not ln.startswith("Hint:")) or type(exc).__name__


def load_collision_geometry(robot) -> Tuple[List[pin.GeometryObject], str]:
    """``(geometry objects, reason)`` of a :class:`~wrenchplan.model.RobotModel`: the URDF's
    ``<collision>`` geometry (meshes resolved with ``spec.package_dirs``), from the URDF text
    the model was built from. ``reason`` is set (and the list empty) when the URDF has no
    collision geometry; a mesh that cannot be loaded is an
    :class:`~wrenchplan.errors.InputError` naming the spec's ``urdf``."""
    m = robot.model
    dirs = [str(p) for p in robot.spec.package_dirs]
    text = getattr(robot, "urdf_text", None)  # the URDF the model was built from
    try:  # package_dirs by keyword: given by position it is taken for a GeometryModel
        with native_stdout("pinocchio/coal"):
            gm = (pin.buildGeomFromUrdfString(m, text, pin.COLLISION, package_dirs=dirs) if text is not None
                  else pin.buildGeomFromUrdf(m, str(robot.spec.urdf), pin.COLLISION, package_dirs=dirs))
    except (ValueError, RuntimeError, OSError) as exc:  # a mesh file coal cannot read (a spec file's
        # missing meshes are refused when it is read): bad input, not a plan without a clearance check
        raise InputError(f"the collision geometry cannot be loaded: {_one_line(exc)}",
                         robot.spec.source, "urdf") from None
    geoms = list(gm.geometryObjects)
    if not geoms:
        return [], f"the URDF of {robot.spec.name} has no <collision> geometry"
    return geoms, ""
