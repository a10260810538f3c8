"""The plan under verification: task, model, one state, its analysis and its stored verdict.

Built from a stored results folder (:func:`wrenchplan.io.plan_file.load_plan`, via
:meth:`VerifyPlan.from_stored`) or directly from a state (:meth:`VerifyPlan.of_state`, for
scripts and tests). Nothing is read here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from ..statics.analysis import StateAnalysis, analyze_state
from ..errors import InputError
from ..io.plan_file import STATES  # the states a results folder holds (one tuple for io, verify, api)
from ..model import RobotModel
from ..state import State
from ..spec.task_spec import TaskSpec
from ..verdict import Verdict


@dataclass(frozen=True)
class VerifyPlan:
    """What ``verify`` needs of a plan.

    Attributes:
        task, model: the task and the robot the plan was solved for.
        state_name: ``"optimized"`` or ``"unoptimized"``; state: that state.
        analysis: :func:`~wrenchplan.statics.analysis.analyze_state` of it (maps, vertex check).
        verdict: the verdict the solve stored for it (``solution.json``), before any
            verification; ``verify`` joins its results to it.
        folder: the results folder (``None`` for a plan built in memory).
    """

    task: TaskSpec
    model: RobotModel
    state_name: str
    state: State
    analysis: StateAnalysis
    verdict: Verdict
    folder: Optional[Path] = None

    @classmethod
    def from_stored(cls, stored, state_name: str = "optimized") -> "VerifyPlan":
        """From a :class:`~wrenchplan.io.plan_file.StoredPlan`; the verdict is the solve's
        (``solution.json``), not one joined from an earlier ``verify.json``."""
        if state_name not in STATES:
            raise InputError(f"unknown state '{state_name}'", key="state", choices=STATES)
        state = stored.state(state_name)
        src = stored.record if state_name == "optimized" else stored.record["unoptimized"]
        verdict = Verdict.from_dict(src["verdict"])
        return cls(stored.task, stored.model, state_name, state, analyze_state(stored.model, stored.task, state),
                   verdict, Path(stored.folder))

    @classmethod
    def of_state(cls, task: TaskSpec, model: RobotModel, state: State, state_name: str = "optimized",
                 folder: Optional[Path] = None) -> "VerifyPlan":
        """From a state in memory; the verdict is that of its own analysis."""
        analysis = analyze_state(model, task, state)
        return cls(task, model, state_name, state, analysis, analysis.verdict, folder)
