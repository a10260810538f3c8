"""Data of a Chapter 2 scenario run (no file I/O: the CLI writes it; figures in mast.figures).

``scenario_dataset``: an xarray Dataset over ``(controller, time)`` with ``q``, ``v``, ``tau_a``,
``x_s``, ``x_s_error``, ``ee``, ``ee_desired``, ``ee_error`` (SI units in the attributes);
``scenario_summary``: the metrics and the ratios of the baselines to the proposed controller.
"""

from __future__ import annotations

from typing import Dict

import numpy as np

from .robot import MastRobot
from .scenarios import ControllerRun, ScenarioSpec


def scenario_dataset(robot: MastRobot, spec: ScenarioSpec, runs: Dict[str, ControllerRun]):
    """All recorded time series of ``runs`` in one Dataset (NetCDF-ready)."""
    import xarray as xr

    from .._version import __version__

    names = list(runs)
    first = runs[names[0]]
    stack = lambda f: np.stack([f(runs[n]) for n in names])
    joints = list(robot.rm.joint_names)
    act = [joints[i] for i in robot.act]
    ds = xr.Dataset(
        {
            "q": (("controller", "time", "joint"), stack(lambda r: r.sim.q), {"units": "rad or m"}),
            "v": (("controller", "time", "joint"), stack(lambda r: r.sim.v), {"units": "rad/s or m/s"}),
            "tau_a": (("controller", "time", "actuated"), stack(lambda r: r.sim.tau_a), {"units": "N m or N"}),
            "x_s": (("controller", "time", "horizontal"), stack(lambda r: r.sim.x_s), {"units": "m"}),
            "x_s_error": (("controller", "time", "horizontal"), stack(lambda r: r.x_s_error), {"units": "m"}),
            "ee": (("controller", "time", "xyz"), stack(lambda r: r.ee_desired + r.ee_error), {"units": "m"}),
            "ee_desired": (("controller", "time", "xyz"), stack(lambda r: r.ee_desired), {"units": "m"}),
            "ee_error": (("controller", "time", "xyz"), stack(lambda r: r.ee_error), {"units": "m"}),
            "tau_max": (("actuated",), np.asarray(robot.tau_max), {"units": "N m or N"}),
        },
        coords={"controller": names, "time": first.sim.t, "joint": joints, "actuated": act,
                "horizontal": ["x", "y"], "xyz": ["x", "y", "z"]},
        attrs={"scenario": spec.name, "scenario_file": spec.source, "robot": spec.robot, "dt": spec.dt,
               "record_every": spec.record_every, "wrenchplan_version": __version__,
               "convention": "x_s: horizontal position of frame stage_end (thesis eq. 2.10); "
                             "ee: task tool position, world frame"},
    )
    ds["time"].attrs["units"] = "s"
    return ds


def scenario_summary(spec: ScenarioSpec, runs: Dict[str, ControllerRun]) -> dict:
    """Metrics per controller and ``ratio_to_proposed`` of each baseline's RMS errors."""
    out = {"scenario": spec.name, "scenario_file": spec.source, "robot": spec.robot, "duration_s": spec.duration,
           "dt_s": spec.dt, "controllers": {n: dict(r.metrics) for n, r in runs.items()}}
    if "proposed" in runs:
        p = runs["proposed"].metrics
        out["ratio_to_proposed"] = {
            n: {k: (r.metrics[k] / p[k] if p[k] > 0 else None) for k in ("x_s_error_rms_mm", "ee_error_rms_mm")}
            for n, r in runs.items() if n != "proposed"}
    return out
