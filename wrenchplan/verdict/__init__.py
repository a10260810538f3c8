"""The one verdict on a plan: is this state something the robot can be told to do?

A state is a valid plan (docs/method.md, "The wrench polytopes and the inclusion check") when

1. the desired wrench set fits: every vertex of ``W_e^d (+) B_eps`` lies in ``W_e``
   (thesis 3.22, 3.25, 3.26), i.e. every slack of the vertex check is >= 0, and
2. the state itself has no problem: (E) holds, the pose and the contact are reached, the
   joint and torque limits hold, ``Kbar`` and ``K_e`` are positive definite (and, where a
   clearance check ran, no body is closer than the required clearance).

``verify`` adds what the linearisation cannot see: the nonlinear statics at every vertex
and the closed-loop simulation. Their outcomes join the same object
(:meth:`Verdict.with_verification`), so ``solution.json``, ``verify.json``, the CLI exit
code, the report banner and the benchmarks all read one decision.

Statuses (the one vocabulary; the map, its NetCDF codes and its figures import it from here):
``feasible`` (valid by the linear check, not verified), ``infeasible`` (not a valid plan),
``verified`` (valid, and every verification that ran passed), ``fails-nonlinear``,
``fails-simulation``; and the outcomes of a solve that end without a plan, so without a
verdict: ``unreachable`` (the IK found no pose), ``error`` (any other exception).

The parts of a verdict are typed records (:class:`Binding`, :class:`ClearanceSummary`,
:class:`NonlinearSummary`, :class:`DynamicSummary`): each holds the quantities its readers
use as fields, keeps the other stored keys verbatim (``extra``) and the order of the stored
keys, so ``to_dict`` writes exactly what was read or built. A record also reads like the
mapping it is stored as (``record["min_distance"]``, ``record.get(...)``: its ``to_dict``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping, Optional

from .records import (Binding, ClearanceSummary, Collision, DynamicSummary, NonlinearSummary,  # noqa: F401
                      _record)

FEASIBLE, INFEASIBLE, VERIFIED = "feasible", "infeasible", "verified"
FAILS_NONLINEAR, FAILS_SIMULATION = "fails-nonlinear", "fails-simulation"
UNREACHABLE, ERROR = "unreachable", "error"
STATUSES = (FEASIBLE, INFEASIBLE, VERIFIED, FAILS_NONLINEAR, FAILS_SIMULATION)
ACCEPTED = (FEASIBLE, VERIFIED)
NOT_VERDICTS = (UNREACHABLE, ERROR)
# a map point's status (``points/<stem>.json``), and the int8 codes of ``map.nc`` in this order
POINT_STATUSES = (FEASIBLE, INFEASIBLE, UNREACHABLE, ERROR)




@dataclass(frozen=True)
class Verdict:
    """Decision on one state (mappings given for the records are read into them).

    Attributes:
        wrench_set_fits: every vertex slack >= 0 (margins included).
        min_slack: smallest vertex slack, in the unit of ``binding.unit``.
        binding: the (vertex, constraint) pair with the smallest slack (:class:`Binding`).
        min_slack_by_kind: smallest slack per constraint kind (``{"torque": [N m], "contact": [N]}``).
        state_problems: why the state is not a valid plan besides the slacks (text), or ``()``.
        clearance: the collision check (:class:`ClearanceSummary`) or ``None`` when the task
            declares no environment. A check that could not run (no collision geometry) adds
            a note, not a problem: it is never reported as clear.
        nonlinear: the nonlinear static check (:class:`NonlinearSummary`) or ``None``.
        dynamic: the closed-loop simulation (:class:`DynamicSummary`) or ``None``.
    """

    wrench_set_fits: bool
    min_slack: float
    binding: Binding
    min_slack_by_kind: Mapping = field(default_factory=dict)
    state_problems: tuple = ()
    clearance: Optional[ClearanceSummary] = None
    nonlinear: Optional[NonlinearSummary] = None
    dynamic: Optional[DynamicSummary] = None

    def __post_init__(self):
        object.__setattr__(self, "binding", Binding.from_dict(self.binding))
        object.__setattr__(self, "min_slack_by_kind", dict(self.min_slack_by_kind))
        object.__setattr__(self, "state_problems", tuple(self.state_problems))
        for name, cls in (("clearance", ClearanceSummary), ("nonlinear", NonlinearSummary), ("dynamic", DynamicSummary)):
            object.__setattr__(self, name, _record(cls, getattr(self, name)))

    @property
    def plan_valid(self) -> bool:
        """The linear check: the set fits and the state has no problem."""
        return bool(self.wrench_set_fits) and not self.state_problems

    @property
    def status(self) -> str:
        """One of :data:`STATUSES` (see the module docstring)."""
        if not self.plan_valid:
            return INFEASIBLE
        if self.nonlinear is not None and not self.nonlinear.passed:
            return FAILS_NONLINEAR
        if self.dynamic is not None and not self.dynamic.passed:
            return FAILS_SIMULATION
        if self.nonlinear is not None or self.dynamic is not None:
            return VERIFIED
        return FEASIBLE

    @property
    def accepted(self) -> bool:
        """``True`` for ``feasible`` and ``verified``: the exit code 0 of every command."""
        return self.status in ACCEPTED

    @property
    def feasible(self) -> bool:
        """Alias of :attr:`accepted`."""
        return self.accepted

    @property
    def point_status(self) -> str:
        """The status a map point records (:data:`POINT_STATUSES`): ``feasible`` if accepted, else ``infeasible``."""
        return FEASIBLE if self.accepted else INFEASIBLE

    @property
    def reasons(self) -> tuple:
        """Short text of everything that makes the verdict negative (empty when accepted)."""
        out = list(self.state_problems)
        if not self.wrench_set_fits:
            b = self.binding
            out.insert(0, f"wrench set does not fit: {b.constraint} at vertex {b.vertex}, slack {b.slack:.4g} {b.unit}")
        for name, part in (("nonlinear statics", self.nonlinear), ("simulation", self.dynamic)):
            if part is not None and not part.passed:
                out.append(f"{name} failed" + (f": {part.failures[0]}" if part.failures else ""))
        return tuple(out)

    def with_verification(self, nonlinear=None, dynamic=None) -> "Verdict":
        """The same verdict with the results of ``verify`` joined (records or their mappings)."""
        return replace(self, nonlinear=nonlinear if nonlinear is not None else self.nonlinear,
                       dynamic=dynamic if dynamic is not None else self.dynamic)

    def with_clearance(self, clearance) -> "Verdict":
        """The same verdict with a clearance check joined (a record or its mapping; a
        too-close pair is a state problem)."""
        if clearance is None:
            return self
        clearance = ClearanceSummary.from_dict(clearance)
        return replace(self, clearance=clearance, state_problems=self.state_problems + tuple(clearance.problems()))

    @property
    def notes(self) -> tuple:
        """What the verdict could not check (e.g. no collision geometry): never a silent pass;
        and the clearance check's own notes (collision pairs set up automatically)."""
        cl = self.clearance
        if cl is None:
            return ()
        if not cl.ran:
            return (f"clearance not checked: {cl.reason if cl.reason is not None else 'unknown reason'}",) + cl.notes
        return cl.notes

    def to_dict(self) -> dict:
        """JSON-ready form (``solution.json["verdict"]``, ``verify.json["verdict"]``)."""
        return {
            "status": self.status,
            "accepted": self.accepted,
            "plan_valid": self.plan_valid,
            "wrench_set_fits": bool(self.wrench_set_fits),
            "min_slack": float(self.min_slack),
            "binding": self.binding.to_dict(),
            "min_slack_by_kind": dict(self.min_slack_by_kind),
            "state_problems": list(self.state_problems),
            "reasons": list(self.reasons),
            "notes": list(self.notes),
            "clearance": None if self.clearance is None else self.clearance.to_dict(),
            "nonlinear": None if self.nonlinear is None else self.nonlinear.to_dict(),
            "dynamic": None if self.dynamic is None else self.dynamic.to_dict(),
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> "Verdict":
        """Inverse of :meth:`to_dict` (``status``, ``accepted`` and ``reasons`` are recomputed)."""
        return cls(
            wrench_set_fits=bool(data["wrench_set_fits"]), min_slack=float(data["min_slack"]),
            binding=dict(data["binding"]), min_slack_by_kind=dict(data.get("min_slack_by_kind", {})),
            state_problems=tuple(data.get("state_problems", ())), clearance=data.get("clearance"),
            nonlinear=data.get("nonlinear"), dynamic=data.get("dynamic"),
        )


def judge(check, state_problems: tuple, clearance=None) -> Verdict:
    """The verdict of a state from its vertex check
    (:class:`~wrenchplan.statics.feasibility.FeasibilityCheck`) and its state problems."""
    v = Verdict(check.fits, check.min_slack, check.binding, check.min_slack_by_kind(), tuple(state_problems))
    return v.with_clearance(clearance)
