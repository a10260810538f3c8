"""IK seeding (thesis 3.38): deterministic starts and the PMI IK runs from them.

The solve takes the first converged run as its initial guess; the restoration takes the
later ones as new starts (:mod:`wrenchplan.solve.restoration`).
"""

from __future__ import annotations

import logging
from dataclasses import replace
from typing import Iterator, Optional

import numpy as np

from ..collision.clearance import collision_model
from ..errors import UnreachableError
from .ik import IKResult, IKTarget, solve_pmi_ik
from ..model import RobotModel
from ..surfaces import closest_point
from ..spec.task_spec import TaskSpec

log = logging.getLogger("wrenchplan")


def ik_seeds(model: RobotModel, count: int, seed: int, warm_start: Optional[np.ndarray] = None):
    """Deterministic IK starts: ``warm_start`` when given (e.g. a neighbour's plan in a map),
    the mid-range of the joint limits (base at rest), then random configurations in the
    middle 60 % of the limits drawn from ``seed``."""
    lo, hi = model.q_lower, model.q_upper
    if warm_start is not None:
        yield np.clip(np.asarray(warm_start, dtype=float), lo, hi)
    mid = 0.5 * (lo + hi)
    mid[model.flex_idx] = 0.0
    yield mid
    rng = np.random.default_rng(seed)
    for _ in range(count - 1):
        q = mid + 0.3 * (hi - lo) * rng.uniform(-1.0, 1.0, len(mid))
        q[model.flex_idx] = 0.0
        yield q


def ik_targets(model: RobotModel, task: TaskSpec):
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


def ik_solutions(model: RobotModel, task: TaskSpec, warm_start: Optional[np.ndarray] = None) -> Iterator[IKResult]:
    """PMI IK (3.38) from the deterministic seeds, yielding every run that converges; raise
    :class:`UnreachableError` when none does (the best error names the target)."""
    targets = ik_targets(model, task)
    cm = collision_model(model, task)
    cm = cm if cm is not None and cm.ran else None  # bodies pushed apart in the PMI dynamics (issue 12)
    best, found = None, False
    for k, q0 in enumerate(ik_seeds(model, task.solver.ik_seeds, task.solver.seed, warm_start)):
        res = solve_pmi_ik(model, targets, q0, tol=task.solver.pose_tol * 0.1, max_steps=task.solver.ik_max_steps,
                           collision=cm, clearance=task.margins.clearance)
        log.info("ik: seed %d: %s after %d steps, errors %s", k, "converged" if res.success else "not converged",
                 res.iterations, ", ".join(f"{n} {e:.2e}" for n, e in res.errors.items()))
        if best is None or res.residual < best.residual:
            best = res
        if res.success:
            found = True
            yield replace(res, warm=warm_start is not None and k == 0)
    if found:
        return
    from .diagnosis import diagnose

    diag = diagnose(model, task, targets, best, task.solver.ik_seeds, cm)
    cause = diag.causes[0] if diag.causes else None
    raise UnreachableError(diag.headline(), cause.file if cause else task.source,
                           cause.key if cause else "task.position", diag.target, diag.error, diag, task, model)


def initial_guess(model: RobotModel, task: TaskSpec) -> IKResult:
    """The first converged PMI IK solution (3.38)."""
    return next(ik_solutions(model, task))
