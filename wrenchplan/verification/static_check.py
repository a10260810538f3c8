"""The nonlinear static check of a plan, against the linear prediction at the same points.

At every vertex of ``W_e^d`` (and ``samples`` seeded points on its surface) the full
equilibrium (E) with both contacts held rigidly (:mod:`.nonlinear_static`), once with the
least-effort ``tau'`` (docs/method.md) and once with ``tau'`` in the range of
``S_e^dagger(q*)`` (what the PI feedback (3.30) realises at rest). Torque and contact
slacks use the task's torque and contact margins and **no wrench ball**: the ball of the
solve (3.25) pads the linear prediction, which this check replaces by the exact solution.

Two linear minimum slacks therefore appear in ``verify`` outputs, labelled:

* "linear check with wrench ball and margins" — the solve's vertex check (the stored
  verdict's ``min_slack``);
* "linear prediction at the same points and margins as the nonlinear check" —
  ``tau_a* + B_tau df``, ``f_c* + B_c df`` at the same points, no ball: the number the
  nonlinear slack is directly comparable to.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from ..statics.feasibility import check_response
from ..statics.response import TorqueBox, VertexResponse
from ..statics.slack_groups import min_by_group
from ..spec.task_spec import Margins
from .controller import feedback_map
from .nonlinear_static import Equilibrium, solve_with_continuation
from .trajectory import surface_samples

LINEAR_CHECK = "linear check with wrench ball and margins"
LINEAR_PREDICTION = "linear prediction at the same points and margins as the nonlinear check"


@dataclass(frozen=True)
class PointResult:
    """The nonlinear equilibrium at one task wrench and its comparison with the linear maps.

    ``equilibrium``: least-effort ``tau'`` (the check of docs/method.md); ``controller``: ``tau'``
    restricted to the range of ``S_e^dagger(q*)``. ``slacks``, ``controller_slacks`` and
    ``linear_slacks`` (order of ``NonlinearCheck.names``, units ``NonlinearCheck.units``)
    use the same margins; ``linear_*`` from ``B_tau``, ``B_c``.
    """

    label: str
    f_e: np.ndarray
    equilibrium: Equilibrium
    slacks: np.ndarray
    controller: Equilibrium
    controller_slacks: np.ndarray
    linear_tau_a: np.ndarray
    linear_f_c: np.ndarray
    linear_slacks: np.ndarray

    @property
    def min_slack(self) -> float:
        return float(self.slacks.min())

    @property
    def controller_min_slack(self) -> float:
        return float(self.controller_slacks.min()) if self.controller.converged else float("nan")

    @property
    def tau_difference(self) -> float:
        """max ``|tau_a - tau_a^lin|`` [N m] (least-effort solution)."""
        return float(np.abs(self.equilibrium.tau_a - self.linear_tau_a).max())

    @property
    def f_c_difference(self) -> float:
        """max ``|f_c - f_c^lin|`` over the force rows [N] (least-effort solution)."""
        return float(np.abs(self.equilibrium.f_c[:3] - self.linear_f_c[:3]).max())

    @property
    def moment_difference(self) -> float:
        """max ``|m_c - m_c^lin|`` over the moment rows of a 6-row grip [N m] (0 for 3 rows)."""
        return float(np.abs(self.equilibrium.f_c[3:] - self.linear_f_c[3:]).max(initial=0.0))

    @property
    def ok(self) -> bool:
        return (self.equilibrium.converged and self.min_slack >= 0.0
                and self.controller.converged and self.controller_min_slack >= 0.0)


@dataclass(frozen=True)
class NonlinearCheck:
    """The check at every point: ``names``, ``units``, ``kinds`` (``torque`` / ``contact``) of the slack columns."""

    points: Tuple[PointResult, ...]
    names: tuple
    units: tuple
    kinds: tuple

    @property
    def passed(self) -> bool:
        return all(p.ok for p in self.points)

    def failures(self) -> list:
        """Text of each failing point: no equilibrium, or its most violated constraint."""
        out = []
        for p in self.points:
            for eq, s, what in ((p.equilibrium, p.slacks, "least-effort tau'"),
                                (p.controller, p.controller_slacks, "controller tau' in range S_e^dagger(q*)")):
                if not eq.converged:
                    out.append(f"{p.label}: no equilibrium with {what} (residual {eq.residual:.3g} N m "
                               "after continuation)")
                elif s.min() < 0.0:
                    j = int(np.argmin(s))
                    out.append(f"{p.label}: {self.names[j]} slack {s[j]:.4g} {self.units[j]} with {what} "
                               f"(linear prediction {p.linear_slacks[j]:.4g} {self.units[j]})")
        return out

    def _binding(self, attr: str) -> dict:
        S = np.array([getattr(p, attr) for p in self.points])
        i, j = np.unravel_index(int(np.argmin(S)), S.shape)
        return {"point": self.points[i].label, "constraint": self.names[j], "kind": self.kinds[j],
                "slack": float(S[i, j]), "unit": self.units[j]}

    def by_kind(self, attr: str = "slacks") -> dict:
        """Smallest slack per constraint kind, ``{"torque": ..., "contact": ...}`` (their units)."""
        S = np.array([getattr(p, attr) for p in self.points])
        cols = {k: [j for j, kk in enumerate(self.kinds) if kk == k] for k in sorted(set(self.kinds))}
        return {k: float(S[:, c].min()) for k, c in cols.items()}

    def by_group(self, attr: str = "slacks") -> dict:
        """Smallest slack per constraint group, labelled with its unit (:func:`~wrenchplan.statics.slack_groups.min_by_group`)."""
        return min_by_group(np.array([getattr(p, attr) for p in self.points]), self.kinds, self.units)

    def record(self) -> dict:
        """The summary joined to the verdict (:meth:`wrenchplan.verdict.Verdict.with_verification`)."""
        b = self._binding("slacks")
        ctl = [p.controller_min_slack for p in self.points]
        return {
            "passed": self.passed, "min_slack": b["slack"], "unit": b["unit"], "binding": b,
            "min_slack_by_kind": self.by_kind("slacks"), "min_slack_by_group": self.by_group("slacks"),
            "controller_min_slack": float(np.min(ctl)) if all(np.isfinite(ctl)) else None,
            "controller_unit": self._binding("controller_slacks")["unit"] if all(np.isfinite(ctl)) else None,
            "linear_prediction_min_slack": self._binding("linear_slacks")["slack"],
            "linear_prediction_min_slack_by_group": self.by_group("linear_slacks"),
            "linear_prediction": LINEAR_PREDICTION, "points": len(self.points), "failures": self.failures(),
        }


def _slacks(plan, f_e, tau_a, f_c):
    """Slacks at ``(tau_a, f_c)`` with the task's torque and contact margins, no wrench ball."""
    t = plan.task
    marg = Margins(t.margins.torque, t.margins.contact, 0.0)
    n_e = len(f_e)
    resp = VertexResponse(f_e, tau_a, np.zeros((len(tau_a), n_e)), f_c, np.zeros((len(f_c), n_e)))
    c = check_response(np.atleast_2d(f_e), resp, TorqueBox.of(plan.model), marg, t.contact)
    return c.slacks[0], c.names, c.units, c.kinds


def check_nonlinear(plan, samples: int = 0, seed: int = 0) -> NonlinearCheck:
    """Nonlinear equilibrium at every vertex of ``W_e^d`` and ``samples`` surface points of a
    :class:`~wrenchplan.verification.plan.VerifyPlan`, both closures, started from the linear
    prediction (``tau' = S_e^dagger df_e``)."""
    ws, st, mp = plan.task.wrench_set, plan.state, plan.analysis.maps
    P = feedback_map(mp)
    pts = [(f"vertex {i}", v) for i, v in enumerate(ws.vertices)]
    pts += [(f"sample {i}", v) for i, v in enumerate(surface_samples(ws.vertices, samples, seed))]
    out, names, units, kinds = [], (), (), ()
    for label, f_e in pts:
        df = f_e - ws.nominal
        q0, fc0 = st.q + mp.B_q @ df, st.f_c + mp.B_c @ df
        eq = solve_with_continuation(plan.model, st, ws.nominal, f_e, np.concatenate([q0, fc0, P @ df]))
        ctl = solve_with_continuation(plan.model, st, ws.nominal, f_e, np.concatenate([q0, fc0, df]),
                                      closure="controller", P=P)
        lin_tau, lin_fc = st.tau_a + mp.B_tau @ df, st.f_c + mp.B_c @ df
        s, names, units, kinds = _slacks(plan, f_e, eq.tau_a, eq.f_c)
        s_ctl = _slacks(plan, f_e, ctl.tau_a, ctl.f_c)[0]
        s_lin = _slacks(plan, f_e, lin_tau, lin_fc)[0]
        out.append(PointResult(label, np.array(f_e), eq, s, ctl, s_ctl, lin_tau, lin_fc, s_lin))
    return NonlinearCheck(tuple(out), names, units, kinds)
