"""Extra cost terms of the configuration problem (3.33), beyond the thesis's cost.

Each term is a small frozen :class:`ConfigTerm` with ``value(problem, ev) -> float`` (``ev`` an
:class:`~wrenchplan.solve.config_problem.Evaluation`); :class:`~wrenchplan.solve.config_problem.ConfigProblem`
adds them to its cost in the given order. A term may also carry a fit test
(:attr:`ConfigTerm.has_fit_test`, :meth:`ConfigTerm.fits`) that the optimisers stop on and the
restoration asks (:func:`fit_tests`); nobody dispatches on a term's class. The formulation
does not know which stage uses which term:

* :class:`PostureTerm` — ``w |q - q_ref|^2``: the *unoptimised* state of thesis Sec. 3.7.1
  (:mod:`wrenchplan.solve.unoptimized`), with the thesis's weights set to zero;
* :class:`CapacityPenalty` — the vertices of ``W_e^d`` that do not fit at a fixed gain
  ``K_a``, as ``weight * sum max(v, 0)^2`` (feasibility restoration, :mod:`wrenchplan.solve.restoration`;
  not in the thesis).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Sequence, Tuple

import numpy as np

from ..statics.analysis import linearize
from ..errors import NumericalError
from ..statics.feasibility import vertex_slacks

# required scaled slack of the capacity penalty (the same buffer as the stiffness stage's)
CAPACITY_BUFFER = 1e-3


class ConfigTerm:
    """Base of the extra cost terms.

    Attributes:
        has_fit_test: whether :meth:`fits` is a condition on the state (the capacity
            penalty: every vertex fits at its gain), which COBYLA's stall test waits for
            (:func:`wrenchplan.solve.config_opt.solve_configuration`) and the restoration
            asks (class attribute).
    """

    has_fit_test: ClassVar[bool] = False

    def value(self, problem, ev) -> float:
        """The term's cost at the evaluation ``ev`` of ``problem`` [-]."""
        raise NotImplementedError

    def fits(self, problem, ev) -> bool:
        """Whether the state ``ev`` meets the term's fit test (``True`` without one)."""
        return True


def fit_tests(terms: Sequence) -> Tuple[ConfigTerm, ...]:
    """The terms of ``terms`` that carry a fit test (:attr:`ConfigTerm.has_fit_test`), in order."""
    return tuple(t for t in terms if t.has_fit_test)


@dataclass(frozen=True)
class PostureTerm(ConfigTerm):
    """``weight * |q - q_ref|^2`` [rad^2] (no fit test)."""

    q_ref: np.ndarray
    weight: float = 1.0

    def value(self, problem, ev) -> float:
        return self.weight * np.sum((ev.q - self.q_ref) ** 2)


@dataclass(frozen=True)
class CapacityPenalty(ConfigTerm):
    """Vertex slacks of ``W_e^d`` (3.22/3.25) at ``q`` with ``K_a`` held fixed, scaled like
    the stiffness problem (torques by ``tau_lim``, contact by the force scale); its fit
    test: every vertex fits at ``K_a``."""

    K_a: np.ndarray
    weight: float = 1000.0

    has_fit_test: ClassVar[bool] = True

    def inequalities(self, problem, ev) -> np.ndarray:
        """The scaled vertex slacks as values ``<= 0`` (``10`` each where ``Kbar`` is singular)."""
        m, t = problem.model, problem.task
        n_cols = 2 * m.n_a + len(t.contact.names())
        try:
            _, mp = linearize(m, ev.q, ev.f_c, problem.f_e, self.K_a, t.task_rows, t.contact.rows, check=False, parts=False)
        except NumericalError:
            return np.full(len(t.wrench_set.vertices) * n_cols, 10.0)
        slacks = vertex_slacks(t.wrench_set.vertices - problem.f_e, ev.tau_a, mp.B_tau, ev.f_c, mp.B_c,
                               problem.box, t.margins, t.contact)
        scales = np.concatenate([np.repeat(problem.tau_lim, 2), np.full(n_cols - 2 * m.n_a, problem.force_scale)])
        return CAPACITY_BUFFER - (slacks / scales).ravel()

    def value(self, problem, ev) -> float:
        return self.weight * np.sum(np.maximum(self.inequalities(problem, ev), 0.0) ** 2)

    def fits(self, problem, ev) -> bool:
        """Every vertex fits at ``K_a`` (slacks >= 0; the optimisers' buffer not required)."""
        return float(np.max(self.inequalities(problem, ev))) <= CAPACITY_BUFFER
