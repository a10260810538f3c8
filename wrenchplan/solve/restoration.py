"""The optimisation stages with feasibility restoration (not in the thesis).

Round 0 is the thesis's sequence: (3.33) from the IK guess, then (3.34) — by default with
the capacity penalty of the restoration already in (3.33), at the default gain (the
geometric mean of the ``K_a`` bounds; ``solver.capacity_in_round0: false`` gives the
thesis's plain (3.33)); from a map's warm start (a neighbour's plan, ``IKResult.warm``) its
(3.33) takes :data:`~wrenchplan.solve.config_opt.WARM_STEP_SCALE` times the cold initial steps. While no ``K_a``
fits, a restoration round re-solves (3.33) with a :class:`~wrenchplan.solve.config_terms.CapacityPenalty`
on the vertices that do not fit at the best ``K_a`` so far, then (3.34): round 1 starts from
the best configuration, later rounds from the IK solutions of the next seeds. The best
round is kept (deterministic).

Every round's (3.33) also carries ``solver.weights.posture * |q - q_start|^2`` (default 1
per rad^2, :class:`~wrenchplan.solve.config_terms.PostureTerm`, not in the thesis), ``q_start``
the round's start. Measured (issue 11): with the chart, (3.33) alone reaches lower-cost
configurations farther from the collision-aware IK solution, whose plans failed
``verify --simulate`` on 3 of the 8 reference tasks (bilateral_I, bilateral_II,
pipe_grasp_6d); with the posture term all 8 pass. The projection stayed near the start
only because most of its trial points counted as infeasible.

Before round 0 the tool-joint bound (:mod:`wrenchplan.solve.bounds`) is tried: when it proves
that no configuration and no ``K_a`` can work, the rounds are skipped and the IK state is
returned with the reason. Without a plan after the rounds, the reason is the best round's
binding slack at its best ``K_a`` (:attr:`StagesResult.infeasibility`).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Iterator, Optional

import numpy as np

from ..statics.analysis import torque_overload
from .bounds import Infeasibility, tool_joint_bound
from .cobyla import CobylaResult
from .config_opt import ConfigResult, polish_equalities, solve_configuration
from .config_problem import ConfigProblem, initial_contact_force
from .config_terms import CapacityPenalty, PostureTerm, fit_tests
from .ik import IKResult
from ..model import RobotModel
from ..progress import progress
from ..errors import NumericalError
from .stiffness_opt import FEASIBLE_TOL, StiffnessProblem, StiffnessResult, default_K_a, solve_stiffness
from ..spec.task_spec import TaskSpec

log = logging.getLogger("wrenchplan")
OVERLOAD = 10.0  # a nominal torque this many times its limit is named in the reason


@dataclass(frozen=True)
class StagesResult:
    """The best round: its configuration (3.33) and stiffness (3.34), every round's record,
    and, when there is no plan, why (``None`` when the stages found one)."""

    config: ConfigResult
    stiffness: StiffnessResult
    rounds: tuple
    infeasibility: Optional[Infeasibility] = None


def _log_evaluations(stage: str):
    def report(evals, cost, violation):
        log.info("%s: %d evaluations, cost %.4g, constraint violation %.2e", stage, evals, cost, violation)
    return report


def _round_key(config: ConfigResult, stiff: StiffnessResult):
    """Order of preference between rounds: valid configuration, fitting K_a, lower cost."""
    return (not config.success, not stiff.success, stiff.max_violation, config.cost)


def optimize_with_restoration(model: RobotModel, task: TaskSpec, ik: IKResult, more_seeds: Iterator[IKResult],
                              timings: dict, warm_step: float = 1.0) -> StagesResult:
    """(3.33) then (3.34), with up to ``solver.restoration_rounds`` restoration rounds;
    ``timings`` (``ik``, ``config``, ``stiffness`` [s]) is updated in place. ``warm_step``
    scales round 0's initial steps of (3.33) when ``ik`` ran from a warm start."""
    t0 = time.perf_counter()
    bound = tool_joint_bound(model, task)
    reason = None if bound is None else bound.infeasibility()
    if reason is not None:
        progress("infeasible by the tool-joint bound: %s", reason.message)
        stages = _bound_only(model, task, ik, reason)
        timings["config"] += time.perf_counter() - t0
        return stages
    best = None
    rounds = []
    from_best, stuck = False, False
    for rnd in range(1 + task.solver.restoration_rounds):
        if rnd == 0:
            cap0 = (CapacityPenalty(default_K_a(model)),) if task.solver.capacity_in_round0 else ()
            q_start, f_start, terms = ik.q, None, cap0
        elif not from_best and not stuck:
            from_best = True
            q_start, f_start, terms = best[0].q, best[0].f_c, (CapacityPenalty(best[1].K_a),)
        else:
            t0 = time.perf_counter()
            nxt = next(more_seeds, None)
            timings["ik"] += time.perf_counter() - t0
            if nxt is None:
                break
            q_start, f_start, terms = nxt.q, None, (CapacityPenalty(best[1].K_a),)
        if task.solver.w_posture > 0:  # stay near the round's start (see the module text)
            terms = tuple(terms) + (PostureTerm(np.array(q_start), task.solver.w_posture),)
        scale = warm_step if rnd == 0 and ik.warm else 1.0  # a map neighbour's plan: near its optimum
        t0 = time.perf_counter()
        config = solve_configuration(model, task, q_start, terms, progress=_log_evaluations("config"), f_c0=f_start,
                                     step_scale=scale)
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
        stuck = _stuck(model, task, config, terms)
        rounds[-1]["config_stuck"] = stuck
    config, stiff = best
    reason = None if config.success and stiff.success else _search_reason(model, task, config, stiff)
    return StagesResult(config, stiff, tuple(rounds), reason)


def _stuck(model: RobotModel, task: TaskSpec, config: ConfigResult, terms) -> bool:
    """Whether (3.33) ended with vertices that do not fit at its own penalty's ``K_a``: a
    local minimum of the penalty, which a restart from the same configuration repeats (the
    next round then starts from the next IK seed instead)."""
    capacity = fit_tests(terms)
    if not capacity:
        return False
    problem = ConfigProblem(model, task, terms)
    ev = problem.evaluate(problem.pack(config.q, config.f_c))
    return not all(t.fits(problem, ev) for t in capacity)


def _skipped(x: np.ndarray, cost: float, violation: float) -> CobylaResult:
    return CobylaResult(np.asarray(x), float(cost), float(violation), 0, "skipped: infeasible by the tool-joint bound")


def _bound_only(model: RobotModel, task: TaskSpec, ik: IKResult, reason: Infeasibility) -> StagesResult:
    """The IK state on the equality manifold with the default gain: no optimisation runs."""
    problem = ConfigProblem(model, task)
    z = polish_equalities(problem, problem.pack(ik.q, initial_contact_force(problem, ik.q)))
    ev = problem.evaluate(z)
    eq = float(np.abs(problem.equalities(z)).max())
    ineq = float(np.max(problem.inequalities(z), initial=-np.inf))
    cost = problem.cost(z)
    config = ConfigResult(ev.q, ev.f_c, ev.tau_a, _skipped(z, cost, max(ineq, 0.0)), eq, ineq, cost)
    K_a = default_K_a(model)
    violation = np.inf
    try:
        sp = StiffnessProblem(model, task, ev.q, ev.tau_a, ev.f_c, task.solver.K_a_full)
        x = sp.default_x()
        violation = max(float(np.max(sp.inequalities(x))), 0.0)
        cost_k = sp.cost(x)
    except NumericalError:
        x, cost_k = np.diag(K_a), np.inf
    stiff = StiffnessResult(K_a, _skipped(x, cost_k, violation), violation, 0)
    rounds = ({"round": 0, "config_evaluations": 0, "stiffness_evaluations": 0, "config_valid": config.success,
               "stiffness_violation": violation, "skipped": reason.kind},)
    return StagesResult(config, stiff, rounds, reason)


def _search_reason(model: RobotModel, task: TaskSpec, config: ConfigResult, stiff: StiffnessResult) -> Infeasibility:
    """The best round's binding (vertex, constraint) at its best ``K_a`` (not a proof)."""
    if not config.success:
        joint, tau, ratio = torque_overload(model, config.tau_a)
        overload = ""
        if ratio >= OVERLOAD:  # an absurd task (a wrench far beyond the limits): say by how much
            overload = f"; the best one needs {tau:.3g} at {joint}, {ratio:.3g} times its torque limit"
        return Infeasibility("search", f"no configuration meets the pose, contact and nominal torque limits "
                             f"(equality residual {config.equality_residual:.3g}, inequality {config.inequality_violation:.3g})"
                             + overload, joint if overload else None, None,
                             -float(max(config.inequality_violation, config.equality_residual)), "")
    try:
        sp = StiffnessProblem(model, task, config.q, config.tau_a, config.f_c, task.solver.K_a_full)
        _, chk = sp.check(sp.x_of(stiff.K_a))
    except NumericalError as exc:
        return Infeasibility("search", f"the best state's stiffness is singular: {exc}", None, None, -np.inf, "")
    b = chk.binding
    if b["slack"] >= 0:
        msg = (f"every vertex fits at the best K_a (min slack {b['slack']:.3g} {b['unit']}), but the stiffness "
               f"constraints (deflection, stability margin) stay violated by {stiff.max_violation:.3g} (scaled)")
    else:
        msg = (f"no K_a found: at the best configuration and K_a, {b['constraint']} at vertex {b['vertex']} "
               f"has slack {b['slack']:.3g} {b['unit']} (scaled violation {stiff.max_violation:.3g} > {FEASIBLE_TOL:g})")
    return Infeasibility("search", msg, b["constraint"], b["vertex"], float(b["slack"]), b["unit"])
