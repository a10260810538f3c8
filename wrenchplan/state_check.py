"""``check-polytope`` as a library call: read the files, analyse the state, build the sets."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Dict

import numpy as np

from .task_sanity import check_task
from .clearance import clearance_summary
from .analysis import StateAnalysis, analyze_state, polytopes_of
from .errors import InputError, NumericalError
from .io.robot_file import read_robot_spec
from .io.state_file import read_state
from .io.task_file import read_task
from .model import RobotModel
from .polytope import Polytope, polytope_from_vertices
from .state import State
from .task_spec import TaskSpec
from .wrench_space import WrenchPolytopes, section


@dataclass(frozen=True)
class PolytopeCheck:
    """A state checked against a task."""

    model: RobotModel
    task: TaskSpec
    state: State
    analysis: StateAnalysis
    polytopes: WrenchPolytopes

    @property
    def verdict(self):
        """The one verdict on this state (:class:`~wrenchplan.verdict.Verdict`)."""
        return self.analysis.verdict

    def mesh_polytopes(self) -> Dict[str, Polytope]:
        """3D sets for meshes: the sets themselves, or force and moment sections in 6D."""
        p = self.polytopes
        sets = {"W_e_d": p.desired, "W_e_tau": p.torque, "W_e_c": p.contact, "W_e": p.feasible}
        sets = {k: v for k, v in sets.items() if v is not None}
        if self.task.task_rows == 3:
            return sets
        out = {}
        f0 = self.task.wrench_set.nominal
        for label, fixed in (("force", np.arange(3, 6)), ("moment", np.arange(3))):
            for key, poly in sets.items():
                if key == "W_e_d":
                    keep = np.setdiff1d(np.arange(6), fixed)
                    out[f"{key}:{label}"] = _desired_projection(poly, keep, f"{key}:{label}")
                else:
                    out[f"{key}:{label}"] = section(poly, fixed, f0[fixed], f"{key}:{label}")
        return out


def _desired_projection(poly: Polytope, keep: np.ndarray, name: str) -> Polytope:
    return polytope_from_vertices(poly.vertices[:, keep], name)


def load_task_and_model(task_path: Path):
    """Read the task file and build the robot model it names."""
    task = read_task(Path(task_path))
    model = RobotModel(read_robot_spec(task.robot_file))
    check_task(task, model)
    return task, model


def check_state(model: RobotModel, task: TaskSpec, state: State, with_contact: bool = True) -> PolytopeCheck:
    """Analyse a state, check its clearance by the collision meshes (issue 12) and compute
    its wrench polytopes; the verdict joins the clearance."""
    analysis = analyze_state(model, task, state, with_contact)
    analysis = replace(analysis, verdict=analysis.verdict.with_clearance(clearance_summary(model, task, state.q)))
    return PolytopeCheck(model, task, state, analysis, polytopes_of(model, task, state, analysis))


def check_stored(folder: Path, state_name: str = "optimized", with_contact: bool = True):
    """``wrenchplan check-polytope DIR``: a stored plan's state re-checked with the task and
    robot it was planned with; returns the check and the plan's input changes."""
    from .io.plan_file import load_plan

    stored = load_plan(Path(folder))
    try:
        return check_state(stored.model, stored.task, stored.state(state_name), with_contact), stored.input_changes
    except NumericalError as exc:
        raise InputError(f"{exc} at this state", Path(folder) / "solution.json", "K_a") from None


def check_files(task_path: Path, state_path: Path, with_contact: bool = True) -> PolytopeCheck:
    """``wrenchplan check-polytope TASK STATE``."""
    task, model = load_task_and_model(task_path)
    state = read_state(Path(state_path), model, task.contact.rows)
    try:
        return check_state(model, task, state, with_contact)
    except NumericalError as exc:
        raise InputError(f"{exc} at this state", state_path, "K_a") from None
