"""``check-polytope`` as a library call on records: analyse a state, join its clearance, build the sets.

File loading lives in :mod:`wrenchplan.api` (``load_task``, ``check_files``, ``check_stored``)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Dict

import numpy as np

from ..collision.clearance import clearance_summary
from ..statics.analysis import StateAnalysis, analyze_state, polytopes_of
from ..model import RobotModel
from ..statics.polytope import Polytope, polytope_from_vertices
from ..state import State
from ..spec.task_spec import TaskSpec
from ..statics.wrench_space import WrenchPolytopes, section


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


def check_state(model: RobotModel, task: TaskSpec, state: State, with_contact: bool = True) -> PolytopeCheck:
    """Analyse a state, check its clearance by the collision meshes (issue 12) and compute
    its wrench polytopes; the verdict joins the clearance."""
    analysis = analyze_state(model, task, state, with_contact)
    analysis = replace(analysis, verdict=analysis.verdict.with_clearance(clearance_summary(model, task, state.q)))
    return PolytopeCheck(model, task, state, analysis, polytopes_of(model, task, state, analysis))
