"""What `wrenchplan robot` shows of a robot model: its joint table summary, the gravity-loaded
base (``S_f^T g(q) + K_f q_f = 0`` with ``q_a`` at neutral, :func:`gravity_loaded`), the
collision set-up and the ``robot.json`` record.

Units: positions [m], angles [rad], masses [kg], residuals [N m].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from .gravity_sag import gravity_loaded
from .summary import summarize


@dataclass(frozen=True)
class RobotDescription:
    """The summary (:func:`~wrenchplan.robot_build.summary.summarize`), the gravity sag
    (``q_f`` [rad], ``residual`` [N m], ``success``, ``support_shift`` / ``task_shift`` [m]),
    the collision summary, the neutral and gravity-loaded configurations and the record."""

    summary: object
    sag: dict
    pairs: object
    q_neutral: np.ndarray = field(repr=False)
    q_loaded: np.ndarray = field(repr=False)
    record: dict = field(repr=False)


def describe_robot(model, spec_path, pairs, out_dir, written: Sequence = ()) -> RobotDescription:
    """Describe ``model`` (read from ``spec_path``) with its collision summary ``pairs``
    (:func:`~wrenchplan.collision.spec_model.collision_summary`); ``out_dir`` and ``written``
    (the generated SRDF / pairs files) are recorded in ``robot.json``."""
    summary = summarize(model)
    q0 = model.neutral()
    loaded = gravity_loaded(model, q0)
    shift = [float(np.linalg.norm(model.placement(loaded.q, f).translation - model.placement(q0, f).translation))
             for f in (model.support_frame, model.task_frame)]
    sag = {"q_f": loaded.q[model.flex_idx], "residual": loaded.residual, "success": loaded.success,
           "support_shift": shift[0], "task_shift": shift[1]}
    record = {"robot": summary.name, "spec": str(Path(spec_path).resolve()), "mass": summary.mass, "com": summary.com,
              "joints": [{k: v for k, v in vars(r).items() if v is not None} for r in summary.joints],
              "frames": list(summary.frames), "support_frame": model.spec.support_frame,
              "task_frame": model.spec.task_frame, "locked_joints": dict(model.spec.locked_joints),
              "q_neutral": q0, "q_gravity_loaded": loaded.q, "gravity_loaded": sag, "out": str(out_dir),
              "collision": pairs.to_dict(), "tool_frames": [w.message() for w in pairs.tool_frames],
              "written": [str(f) for f in written]}
    return RobotDescription(summary, sag, pairs, q0, loaded.q, record)
