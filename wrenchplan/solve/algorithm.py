"""Algorithm 1 of the thesis as one library call: IK -> (3.33) -> (3.34) -> check.

The stages live in their own modules (:mod:`.seeding`, :mod:`.restoration`,
:mod:`.unoptimized`); this one orchestrates them, times them and returns a :class:`Plan`
whose :attr:`Plan.verdict` is the one verdict of the optimised state.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..beside import beside
from .bounds import Infeasibility
from .check import PolytopeCheck, check_state
from .config_opt import ConfigResult
from .ik import IKResult
from ..model import RobotModel
from ..progress import progress
from .restoration import optimize_with_restoration
from .seeding import ik_solutions
from ..state import State
from .task_sanity import check_task
from .stiffness_opt import StiffnessResult
from ..spec.task_spec import TaskSpec
from .unoptimized import unoptimized_state

log = logging.getLogger("wrenchplan")


@dataclass(frozen=True)
class Plan:
    """The output of ``solve``.

    Attributes:
        task, model: inputs.
        ik: initial guess (3.38).
        config: nominal configuration (3.33).
        stiffness: active stiffness (3.34).
        optimized: the check of ``(q*, tau_a*, f_c*, K_a*)``.
        unoptimized: the check of the unoptimised state (``None`` when not asked for).
        timings: wall time per stage [s].
        rounds: the record of every optimisation round.
        infeasibility: why there is no plan (a sound bound, or the best search result), or ``None``.
    """

    task: TaskSpec
    model: RobotModel
    ik: IKResult
    config: ConfigResult
    stiffness: StiffnessResult
    optimized: PolytopeCheck
    unoptimized: Optional[PolytopeCheck]
    timings: dict
    rounds: tuple = ()
    infeasibility: Optional[Infeasibility] = None

    @property
    def verdict(self):
        """The verdict on the optimised state (:class:`~wrenchplan.verdict.Verdict`)."""
        return self.optimized.verdict

    @property
    def feasible(self) -> bool:
        """``verdict.accepted``: the one decision (no other place decides feasibility)."""
        return self.verdict.accepted

    @property
    def evaluations(self) -> dict:
        return {"ik_steps": self.ik.iterations,
                "config": sum(r["config_evaluations"] for r in self.rounds),
                "stiffness": sum(r["stiffness_evaluations"] for r in self.rounds),
                "rounds": len(self.rounds)}


def solve_task(task: TaskSpec, model: RobotModel, warm_start: Optional[np.ndarray] = None,
               fork: Optional[bool] = None, unoptimized: bool = True, warm_step: float = 1.0) -> Plan:
    """Run Algorithm 1 on a parsed task: IK seeding (3.38, :mod:`.seeding`), (3.33) and
    (3.34) with feasibility restoration (:mod:`.restoration`), the check of the optimised
    state, and the unoptimised comparison state (:mod:`.unoptimized`). ``warm_start`` (a
    configuration, e.g. a neighbouring plan's ``q*``) is tried as the first IK seed; when that
    run converges, round 0's (3.33) takes ``warm_step`` times the cold initial steps (a map's
    neighbour is near the point's own optimum: :data:`~wrenchplan.solve.config_opt.WARM_STEP_SCALE`;
    1, the default, for any other start).

    The unoptimised state depends on the IK result only, so it is computed in a forked
    child beside (3.33)/(3.34) (:mod:`.beside`; ``fork=None``: when a spare CPU and a
    single-threaded process allow, ``False``: here, after them). The plan is the same to the
    bit either way. ``timings["unoptimized"]`` is that computation's own time and
    ``timings["total"]`` the wall time of the solve (less than the stages' sum when forked).
    ``unoptimized=False`` skips that state (``Plan.unoptimized`` is ``None``; a map point that
    keeps no plan needs only the optimised verdict); the optimised plan is the same.
    """
    check_task(task, model)  # a plane with the robot on its solid side, a contact point off X_c: bad input
    timings = {"ik": 0.0, "config": 0.0, "stiffness": 0.0}
    start = t0 = time.perf_counter()
    solutions = ik_solutions(model, task, warm_start)
    ik = next(solutions)
    timings["ik"] += time.perf_counter() - t0
    progress("ik: residual %.2e m after %d steps", ik.residual, ik.iterations)

    reference = None
    try:
        if unoptimized:
            reference = beside(unoptimized_state, model, task, ik.q, fork=fork)
        stages = optimize_with_restoration(model, task, ik, solutions, timings, warm_step)
        config, stiff = stages.config, stages.stiffness

        t0 = time.perf_counter()
        optimized = check_state(model, task, State(config.q, config.tau_a, config.f_c, stiff.K_a))
        timings["check"] = time.perf_counter() - t0

        unopt_state = None if reference is None else reference.result()
    finally:
        if reference is not None:
            reference.cancel()
    unopt = None
    if unopt_state is not None:
        t0 = time.perf_counter()
        unopt = check_state(model, task, unopt_state)
        timings["unoptimized"] = reference.seconds + time.perf_counter() - t0
    timings["total"] = time.perf_counter() - start
    return Plan(task, model, ik, config, stiff, optimized, unopt, timings, stages.rounds, stages.infeasibility)
