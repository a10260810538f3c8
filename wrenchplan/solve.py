"""Algorithm 1 of the thesis as one library call: IK -> (3.33) -> (3.34) -> check.

Also builds the *unoptimised* state of thesis Sec. 3.7.1 (IK result moved to the nearest
configuration that meets pose, contact, equilibrium and ``f_c in W_c``; default ``K_a``)
and checks it the same way, for comparison.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from .check import PolytopeCheck, check_state, load_task_and_model
from .config_opt import ConfigResult, solve_configuration
from .errors import InputError, UnreachableError
from .ik import IKResult, IKTarget, solve_pmi_ik
from .model import RobotModel
from .state import State
from .stiffness_opt import StiffnessResult, default_K_a, solve_stiffness
from .surface import closest_point
from .task_spec import TaskSpec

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
        unoptimized: the check of the unoptimised state.
        timings: wall time per stage [s].
    """

    task: TaskSpec
    model: RobotModel
    ik: IKResult
    config: ConfigResult
    stiffness: StiffnessResult
    optimized: PolytopeCheck
    unoptimized: PolytopeCheck
    timings: dict
    rounds: tuple = ()

    @property
    def feasible(self) -> bool:
        return self.optimized.analysis.check.feasible and self.config.success

    @property
    def evaluations(self) -> dict:
        return {"ik_steps": self.ik.iterations,
                "config": sum(r["config_evaluations"] for r in self.rounds),
                "stiffness": sum(r["stiffness_evaluations"] for r in self.rounds),
                "rounds": len(self.rounds)}


def ik_seeds(model: RobotModel, count: int, seed: int):
    """Deterministic IK starts: mid-range of the joint limits (base at rest), then random
    configurations in the middle 60 % of the limits drawn from ``seed``."""
    lo, hi = model.q_lower, model.q_upper
    mid = 0.5 * (lo + hi)
    mid[model.flex_idx] = 0.0
    yield mid
    rng = np.random.default_rng(seed)
    for _ in range(count - 1):
        q = mid + 0.3 * (hi - lo) * rng.uniform(-1.0, 1.0, len(mid))
        q[model.flex_idx] = 0.0
        yield q


def _ik_targets(model: RobotModel, task: TaskSpec):
    surf = task.surface
    if task.contact_point is not None:
        support_target = closest_point(surf, task.contact_point)
    else:
        def support_target(p):
            return closest_point(surf, p)
    return [
        IKTarget(model.task_frame, task.position, task.orientation, "task"),
        IKTarget(model.support_frame, support_target, None, "support"),
    ]


def ik_solutions(model: RobotModel, task: TaskSpec) -> Iterator[IKResult]:
    """PMI IK (3.38) from the deterministic seeds, yielding every run that converges; raise
    :class:`UnreachableError` when none does (the best error names the target)."""
    targets = _ik_targets(model, task)
    best, found = None, False
    for k, q0 in enumerate(ik_seeds(model, task.solver.ik_seeds, task.solver.seed)):
        res = solve_pmi_ik(model, targets, q0, tol=task.solver.pose_tol * 0.1, max_steps=task.solver.ik_max_steps)
        log.info("ik: seed %d: %s after %d steps, errors %s", k, "converged" if res.success else "not converged",
                 res.iterations, ", ".join(f"{n} {e:.2e}" for n, e in res.errors.items()))
        if best is None or res.residual < best.residual:
            best = res
        if res.success:
            found = True
            yield res
    if found:
        return
    worst = max(best.errors, key=best.errors.get)
    key = "task.position" if worst.startswith("task") else ("support.contact_point" if task.contact_point is not None else "support")
    what = "tool" if worst.startswith("task") else "support hand"
    raise UnreachableError(
        f"the {what} cannot reach its target: best error {best.errors[worst]:.4f} "
        f"{'rad' if 'rotation' in worst else 'm'} after {task.solver.ik_seeds} IK seeds",
        task.source, key, worst, best.errors[worst],
    )


def initial_guess(model: RobotModel, task: TaskSpec) -> IKResult:
    """The first converged PMI IK solution (3.38)."""
    return next(ik_solutions(model, task))


def _progress(stage: str):
    def report(evals, cost, violation):
        log.info("%s: %d evaluations, cost %.4g, constraint violation %.2e", stage, evals, cost, violation)
    return report


def _round_key(config: ConfigResult, stiff: StiffnessResult):
    """Order of preference between rounds: valid configuration, fitting K_a, lower cost."""
    return (not config.success, stiff.max_violation > 0.0, stiff.max_violation, config.cost)


def solve_task(task: TaskSpec, model: RobotModel) -> Plan:
    """Run Algorithm 1 on a parsed task, with feasibility-restoration rounds.

    Round 0 is the thesis's sequence: (3.33) from the IK guess, then (3.34). While no
    ``K_a`` fits, a restoration round re-solves (3.33) with a penalty on the vertices that do
    not fit at the best ``K_a`` so far, then (3.34): round 1 starts from the best
    configuration, later rounds from the IK solutions of the next seeds. The best round
    is kept (deterministic).
    """
    timings = {"ik": 0.0, "config": 0.0, "stiffness": 0.0}
    t0 = time.perf_counter()
    solutions = ik_solutions(model, task)
    ik = next(solutions)
    timings["ik"] += time.perf_counter() - t0
    log.info("ik: residual %.2e m after %d steps", ik.residual, ik.iterations)

    best = None
    rounds = []
    for rnd in range(1 + task.solver.restoration_rounds):
        if rnd == 0:
            q_start, f_start, cap = ik.q, None, None
        elif rnd == 1:
            q_start, f_start, cap = best[0].q, best[0].f_c, best[1].K_a
        else:
            t0 = time.perf_counter()
            nxt = next(solutions, None)
            timings["ik"] += time.perf_counter() - t0
            if nxt is None:
                break
            q_start, f_start, cap = nxt.q, None, best[1].K_a
        t0 = time.perf_counter()
        config = solve_configuration(model, task, q_start, progress=_progress("config"), capacity_K_a=cap, f_c0=f_start)
        timings["config"] += time.perf_counter() - t0
        log.info("config (round %d): %s, %d evaluations, cost %.4g, equality residual %.1e, inequality %.1e",
                 rnd, config.cobyla.status, config.cobyla.evaluations, config.cost, config.equality_residual,
                 config.inequality_violation)
        t0 = time.perf_counter()
        stiff = solve_stiffness(model, task, config.q, config.tau_a, config.f_c, progress=_progress("stiffness"))
        timings["stiffness"] += time.perf_counter() - t0
        log.info("stiffness (round %d): %d evaluations, violation %.2e", rnd, stiff.evaluations, stiff.max_violation)
        rounds.append({"round": rnd, "config_evaluations": config.cobyla.evaluations,
                       "stiffness_evaluations": stiff.evaluations, "config_valid": config.success,
                       "stiffness_violation": stiff.max_violation})
        if best is None or _round_key(config, stiff) < _round_key(*best):
            best = (config, stiff)
        if config.success and stiff.success:
            break
    config, stiff = best

    t0 = time.perf_counter()
    optimized = check_state(model, task, State(config.q, config.tau_a, config.f_c, stiff.K_a))
    timings["check"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    ref = solve_configuration(model, task, ik.q, reference_only=True)
    unopt = check_state(model, task, State(ref.q, ref.tau_a, ref.f_c, default_K_a(model)))
    timings["unoptimized"] = time.perf_counter() - t0
    timings["total"] = sum(timings.values())
    return Plan(task, model, ik, config, stiff, optimized, unopt, timings, tuple(rounds))


def solve_file(task_path: Path) -> Plan:
    """``wrenchplan solve TASK``: read and solve."""
    task, model = load_task_and_model(Path(task_path))
    if task.solver.max_evals_config <= 0 or task.solver.max_evals_stiffness <= 0:
        raise InputError("evaluation budget must be > 0", task.source, "solver.max_evals")
    return solve_task(task, model)
