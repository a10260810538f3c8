"""The optimisation stages with feasibility restoration (not in the thesis).

Round 0 is the thesis's sequence: (3.33) from the IK guess, then (3.34) — by default with
the capacity penalty of the restoration already in (3.33), at the default gain (the
geometric mean of the ``K_a`` bounds; ``solver.capacity_in_round0: false`` gives the
thesis's plain (3.33)). While no ``K_a``
fits, a restoration round re-solves (3.33) with a :class:`~wrenchplan.config_terms.CapacityPenalty`
on the vertices that do not fit at the best ``K_a`` so far, then (3.34): round 1 starts from
the best configuration, later rounds from the IK solutions of the next seeds. The best
round is kept (deterministic).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Iterator

from .config_opt import ConfigResult, solve_configuration
from .config_terms import CapacityPenalty
from .ik import IKResult
from .model import RobotModel
from .progress import progress
from .stiffness_opt import StiffnessResult, default_K_a, solve_stiffness
from .task_spec import TaskSpec

log = logging.getLogger("wrenchplan")


@dataclass(frozen=True)
class StagesResult:
    """The best round: its configuration (3.33) and stiffness (3.34), and every round's record."""

    config: ConfigResult
    stiffness: StiffnessResult
    rounds: tuple


def _log_evaluations(stage: str):
    def report(evals, cost, violation):
        log.info("%s: %d evaluations, cost %.4g, constraint violation %.2e", stage, evals, cost, violation)
    return report


def _round_key(config: ConfigResult, stiff: StiffnessResult):
    """Order of preference between rounds: valid configuration, fitting K_a, lower cost."""
    return (not config.success, not stiff.success, stiff.max_violation, config.cost)


def optimize_with_restoration(model: RobotModel, task: TaskSpec, ik: IKResult, more_seeds: Iterator[IKResult],
                              timings: dict) -> StagesResult:
    """(3.33) then (3.34), with up to ``solver.restoration_rounds`` restoration rounds;
    ``timings`` (``ik``, ``config``, ``stiffness`` [s]) is updated in place."""
    best = None
    rounds = []
    for rnd in range(1 + task.solver.restoration_rounds):
        if rnd == 0:
            cap0 = (CapacityPenalty(default_K_a(model)),) if task.solver.capacity_in_round0 else ()
            q_start, f_start, terms = ik.q, None, cap0
        elif rnd == 1:
            q_start, f_start, terms = best[0].q, best[0].f_c, (CapacityPenalty(best[1].K_a),)
        else:
            t0 = time.perf_counter()
            nxt = next(more_seeds, None)
            timings["ik"] += time.perf_counter() - t0
            if nxt is None:
                break
            q_start, f_start, terms = nxt.q, None, (CapacityPenalty(best[1].K_a),)
        t0 = time.perf_counter()
        config = solve_configuration(model, task, q_start, terms, progress=_log_evaluations("config"), f_c0=f_start)
        timings["config"] += time.perf_counter() - t0
        progress("config (round %d): %s, %d evaluations, cost %.4g, equality residual %.1e, inequality %.1e",
                 rnd, config.cobyla.status, config.cobyla.evaluations, config.cost, config.equality_residual,
                 config.inequality_violation)
        t0 = time.perf_counter()
        stiff = solve_stiffness(model, task, config.q, config.tau_a, config.f_c, progress=_log_evaluations("stiffness"))
        timings["stiffness"] += time.perf_counter() - t0
        progress("stiffness (round %d): %d evaluations, violation %.2e", rnd, stiff.evaluations, stiff.max_violation)
        rounds.append({"round": rnd, "config_evaluations": config.cobyla.evaluations,
                       "stiffness_evaluations": stiff.evaluations, "config_valid": config.success,
                       "stiffness_violation": stiff.max_violation})
        if best is None or _round_key(config, stiff) < _round_key(*best):
            best = (config, stiff)
        if config.success and stiff.success:
            break
    return StagesResult(best[0], best[1], tuple(rounds))
