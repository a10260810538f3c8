"""Figures of a Chapter 2 scenario run, in the style of thesis Figs. 2.8, 2.12, 2.13 (matplotlib
Agg; returns Figure objects, the CLI saves them)."""

from __future__ import annotations

from typing import Dict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .robot import MastRobot  # noqa: E402
from .scenarios import ControllerRun, ScenarioSpec  # noqa: E402

LABELS = {"proposed": "proposed (2.17)+(2.20)", "impedance": "impedance (2.27)",
          "no_vibration_control": "no vibration control"}


def scenario_figures(robot: MastRobot, spec: ScenarioSpec, runs: Dict[str, ControllerRun]) -> Dict[str, object]:
    """``{file stem: Figure}``: x_s error, EE error, EE path (moving scenarios), torque use."""
    figs = {}
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for name, run in runs.items():
        for k, ax in enumerate(axes):
            ax.plot(run.sim.t, 1e3 * run.x_s_error[:, k], label=LABELS.get(name, name), lw=1)
    for k, ax in enumerate(axes):
        ax.set_ylabel(f"x_s error {'xy'[k]} [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{spec.name}: mast-stage end x_s error")
    figs["x_s_error"] = fig

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name, run in runs.items():
        ax.plot(run.sim.t, 1e3 * np.linalg.norm(run.ee_error, axis=1), label=LABELS.get(name, name), lw=1)
    ax.set_xlabel("time [s]"), ax.set_ylabel("|EE error| [mm]"), ax.grid(alpha=0.3), ax.legend(fontsize=8)
    ax.set_title(f"{spec.name}: task tool position error")
    figs["ee_error"] = fig

    if spec.trajectory.kind != "hold":
        first = next(iter(runs.values()))
        i, j = sorted(np.argsort(np.ptp(first.ee_desired, axis=0))[-2:])   # the two axes the path spans
        fig, ax = plt.subplots(figsize=(5, 5))
        ax.plot(first.ee_desired[:, i], first.ee_desired[:, j], "k--", lw=1.5, label="desired")
        for name, run in runs.items():
            ee = run.ee_desired + run.ee_error
            ax.plot(ee[:, i], ee[:, j], lw=0.8, label=LABELS.get(name, name))
        ax.set_xlabel(f"{'xyz'[i]} [m]"), ax.set_ylabel(f"{'xyz'[j]} [m]"), ax.axis("equal"), ax.legend(fontsize=8)
        ax.set_title(f"{spec.name}: task tool path")
        figs["ee_path"] = fig

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name, run in runs.items():
        use = np.abs(run.sim.tau_a) / robot.tau_max
        ax.plot(run.sim.t, use[:, robot.act_stage].max(axis=1), lw=1, label=f"{LABELS.get(name, name)}: stage")
        ax.plot(run.sim.t, use[:, robot.act_arms].max(axis=1), lw=1, ls=":", label=f"{LABELS.get(name, name)}: arms")
    ax.set_xlabel("time [s]"), ax.set_ylabel("max |tau| / tau_max"), ax.grid(alpha=0.3), ax.legend(fontsize=7)
    figs["torque_use"] = fig
    return figs
