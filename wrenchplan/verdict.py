"""The one verdict on a plan: is this state something the robot can be told to do?

A state is a valid plan (METHOD.md, "What a plan must survive") when

1. the desired wrench set fits: every vertex of ``W_e^d (+) B_eps`` lies in ``W_e``
   (thesis 3.22, 3.25, 3.26), i.e. every slack of the vertex check is >= 0, and
2. the state itself has no problem: (E) holds, the pose and the contact are reached, the
   joint and torque limits hold, ``Kbar`` and ``K_e`` are positive definite (and, where a
   clearance check ran, no body is closer than the required clearance).

``verify`` adds what the linearisation cannot see: the nonlinear statics at every vertex
and the closed-loop simulation. Their outcomes join the same object
(:meth:`Verdict.with_verification`), so ``solution.json``, ``verify.json``, the CLI exit
code, the report banner and the benchmarks all read one decision.

Statuses: ``feasible`` (valid by the linear check, not verified), ``infeasible`` (not a
valid plan), ``verified`` (valid, and every verification that ran passed),
``fails-nonlinear``, ``fails-simulation``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping, Optional

STATUSES = ("feasible", "infeasible", "verified", "fails-nonlinear", "fails-simulation")
ACCEPTED = ("feasible", "verified")


@dataclass(frozen=True)
class Verdict:
    """Decision on one state.

    Attributes:
        wrench_set_fits: every vertex slack >= 0 (margins included).
        min_slack: smallest vertex slack, in the unit of ``binding["unit"]``.
        binding: the (vertex, constraint) pair with the smallest slack: ``vertex``,
            ``constraint``, ``kind`` (``torque`` / ``contact``), ``slack``, ``unit``.
        min_slack_by_kind: smallest slack per constraint kind (``{"torque": [N m], "contact": [N]}``).
        state_problems: why the state is not a valid plan besides the slacks (text), or ``()``.
        clearance: the collision check's summary (``{"ran", "min_distance" [m], "required" [m],
            "pair", "kind", "collisions", ...}``, :func:`wrenchplan.clearance.clearance_summary`)
            or ``None`` when the task declares no environment. A check that could not run
            (no collision geometry) adds a note, not a problem: it is never reported as clear.
        nonlinear: the nonlinear static check's summary (``{"passed", "min_slack", ...}``) or ``None``.
        dynamic: the closed-loop simulation's summary (``{"passed", "max_slip_mm", "rms_error", ...}``) or ``None``.
    """

    wrench_set_fits: bool
    min_slack: float
    binding: Mapping
    min_slack_by_kind: Mapping = field(default_factory=dict)
    state_problems: tuple = ()
    clearance: Optional[Mapping] = None
    nonlinear: Optional[Mapping] = None
    dynamic: Optional[Mapping] = None

    @property
    def plan_valid(self) -> bool:
        """The linear check: the set fits and the state has no problem."""
        return bool(self.wrench_set_fits) and not self.state_problems

    @property
    def status(self) -> str:
        """One of :data:`STATUSES` (see the module docstring)."""
        if not self.plan_valid:
            return "infeasible"
        if self.nonlinear is not None and not self.nonlinear.get("passed", False):
            return "fails-nonlinear"
        if self.dynamic is not None and not self.dynamic.get("passed", False):
            return "fails-simulation"
        if self.nonlinear is not None or self.dynamic is not None:
            return "verified"
        return "feasible"

    @property
    def accepted(self) -> bool:
        """``True`` for ``feasible`` and ``verified``: the exit code 0 of every command."""
        return self.status in ACCEPTED

    @property
    def feasible(self) -> bool:
        """Alias of :attr:`accepted`."""
        return self.accepted

    @property
    def reasons(self) -> tuple:
        """Short text of everything that makes the verdict negative (empty when accepted)."""
        out = list(self.state_problems)
        if not self.wrench_set_fits:
            b = self.binding
            out.insert(0, f"wrench set does not fit: {b['constraint']} at vertex {b['vertex']}, "
                          f"slack {b['slack']:.4g} {b['unit']}")
        for name, part in (("nonlinear statics", self.nonlinear), ("simulation", self.dynamic)):
            if part is not None and not part.get("passed", False):
                out.append(f"{name} failed" + (f": {part['failures'][0]}" if part.get("failures") else ""))
        return tuple(out)

    def with_verification(self, nonlinear: Optional[Mapping] = None, dynamic: Optional[Mapping] = None) -> "Verdict":
        """The same verdict with the results of ``verify`` joined."""
        return replace(self, nonlinear=nonlinear if nonlinear is not None else self.nonlinear,
                       dynamic=dynamic if dynamic is not None else self.dynamic)

    def with_clearance(self, clearance: Optional[Mapping]) -> "Verdict":
        """The same verdict with a clearance check joined (a too-close pair is a state problem)."""
        if clearance is None:
            return self
        problems = list(self.state_problems)
        if clearance.get("ran", False):
            for c in clearance.get("collisions", []):
                problems.append(f"collision: {c['pair'][0]} / {c['pair'][1]} ({c['kind']}) {1e3 * c['distance']:.1f} mm")
            d = clearance.get("min_distance")
            if not clearance.get("collisions") and d is not None and d < clearance["required"]:
                pair = clearance.get("pair") or ("?", "?")
                problems.append(f"clearance: {pair[0]} / {pair[1]} ({clearance.get('kind')}) {1e3 * d:.1f} mm "
                                f"< required {1e3 * clearance['required']:.1f} mm")
        return replace(self, clearance=clearance, state_problems=tuple(problems))

    @property
    def notes(self) -> tuple:
        """What the verdict could not check (e.g. no collision geometry): never a silent pass;
        and the clearance check's own notes (collision pairs set up automatically)."""
        if self.clearance is None:
            return ()
        own = tuple(self.clearance.get("notes", ()))
        if not self.clearance.get("ran", False):
            return (f"clearance not checked: {self.clearance.get('reason', 'unknown reason')}",) + own
        return own

    def to_dict(self) -> dict:
        """JSON-ready form (``solution.json["verdict"]``, ``verify.json["verdict"]``)."""
        return {
            "status": self.status,
            "accepted": self.accepted,
            "plan_valid": self.plan_valid,
            "wrench_set_fits": bool(self.wrench_set_fits),
            "min_slack": float(self.min_slack),
            "binding": dict(self.binding),
            "min_slack_by_kind": dict(self.min_slack_by_kind),
            "state_problems": list(self.state_problems),
            "reasons": list(self.reasons),
            "notes": list(self.notes),
            "clearance": None if self.clearance is None else dict(self.clearance),
            "nonlinear": None if self.nonlinear is None else dict(self.nonlinear),
            "dynamic": None if self.dynamic is None else dict(self.dynamic),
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


def judge(check, state_problems: tuple, clearance: Optional[Mapping] = None) -> Verdict:
    """The verdict of a state from its vertex check
    (:class:`~wrenchplan.feasibility.FeasibilityCheck`) and its state problems."""
    v = Verdict(check.fits, check.min_slack, check.binding, check.min_slack_by_kind(), tuple(state_problems))
    return v.with_clearance(clearance)
