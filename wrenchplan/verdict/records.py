"""The typed records inside a :class:`~wrenchplan.verdict.Verdict` (issue 22).

:class:`Binding` (the binding vertex and constraint), :class:`ClearanceSummary` (with its
:class:`Collision` rows), :class:`NonlinearSummary` and :class:`DynamicSummary`. Each holds the
quantities its readers use as typed fields, keeps the other stored keys verbatim (``extra``)
and the order of the stored keys, so ``to_dict`` writes exactly what was read or built
(``solution.json`` and ``verify.json`` stay as they were). A record also reads like the
mapping it is stored as (``record["min_distance"]``, ``record.get(...)``: its ``to_dict``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Optional, Tuple

def _opt_float(x):
    return None if x is None else float(x)


def _strs(x) -> tuple:
    return tuple(str(s) for s in x)


def _num(x):
    """A number, a vector (tuple) of numbers, or ``None``."""
    if x is None:
        return None
    if isinstance(x, (str, bytes)):
        raise ValueError(f"not a number: {x!r}")
    try:
        return tuple(_opt_float(v) for v in x)
    except TypeError:
        return float(x)


def _num_map(x):
    return None if x is None else {str(k): _opt_float(v) for k, v in dict(x).items()}


def _plain(value):
    """JSON-ready form of a field: records and tuples to dicts and lists."""
    if isinstance(value, _Record):
        return value.to_dict()
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


class _Record(Mapping):
    """Typed fields, the other stored keys (``extra``, kept as they are) and ``key_order``
    (the stored keys in their order; ``None``: the typed fields, then ``extra``). A typed key
    absent from ``key_order`` is absent from the stored mapping (its field holds the default)."""

    __slots__ = ()
    _READ: ClassVar[dict] = {}  # field -> converter of the stored value

    @classmethod
    def _typed(cls) -> tuple:
        return tuple(f.name for f in fields(cls) if f.name not in ("extra", "key_order"))

    def __post_init__(self):
        typed = self._typed()
        extra = dict(self.extra)
        order = tuple(self.key_order) if self.key_order is not None else typed + tuple(extra)
        bad = [k for k in order if k not in typed and k not in extra] + [k for k in extra if k in typed or k not in order]
        if bad or len(set(order)) != len(order):
            raise ValueError(f"{type(self).__name__}: inconsistent stored keys {bad or order}")
        for name, read in self._READ.items():
            value = getattr(self, name)
            if value is not None and not isinstance(value, _Record):
                object.__setattr__(self, name, read(value))
        object.__setattr__(self, "extra", extra)
        object.__setattr__(self, "key_order", order)

    @classmethod
    def from_dict(cls, data: Mapping):
        """The record of a stored mapping (``solution.json``, ``verify.json``, a summary in memory)."""
        if isinstance(data, cls):
            return data
        typed = cls._typed()
        kw = {k: v for k, v in data.items() if k in typed}
        return cls(**kw, extra={k: v for k, v in data.items() if k not in typed}, key_order=tuple(data))

    def to_dict(self) -> dict:
        """The stored mapping: the same keys in the same order as read (or built)."""
        typed = self._typed()
        return {k: _plain(getattr(self, k)) if k in typed else self.extra[k] for k in self.key_order}

    def __getitem__(self, key):
        if key not in self.key_order:
            raise KeyError(key)
        return _plain(getattr(self, key)) if key in self._typed() else self.extra[key]

    def __iter__(self):
        return iter(self.key_order)

    def __len__(self) -> int:
        return len(self.key_order)


@dataclass(frozen=True)
class Binding(_Record):
    """The (vertex, constraint) pair with the smallest slack of the vertex check (thesis 3.26).

    Attributes: vertex (index into ``W_e^d (+) B_eps``), constraint (its name), kind
    (``torque`` / ``contact``), slack [unit], unit (``N m`` joint torques, ``N`` forces,
    ``N m`` grip moments)."""

    vertex: int = -1
    constraint: str = ""
    kind: str = ""
    slack: float = float("nan")
    unit: str = ""
    extra: Mapping = field(default_factory=dict, repr=False)
    key_order: Optional[tuple] = field(default=None, repr=False)
    _READ: ClassVar[dict] = {"vertex": int, "constraint": str, "kind": str, "slack": float, "unit": str}


@dataclass(frozen=True)
class Collision(_Record):
    """One pair in collision: kind (``robot-robot`` ...), pair (two body names), distance [m] (<= 0)."""

    kind: str = ""
    pair: Tuple[str, ...] = ("", "")
    distance: float = 0.0
    extra: Mapping = field(default_factory=dict, repr=False)
    key_order: Optional[tuple] = field(default=None, repr=False)
    _READ: ClassVar[dict] = {"kind": str, "pair": _strs, "distance": float}


@dataclass(frozen=True)
class ClearanceSummary(_Record):
    """The mesh-level collision check of a state (:func:`wrenchplan.collision.clearance.clearance_summary`).

    Attributes: ran (``False``: no collision geometry, ``reason`` says why; never clear),
    min_distance [m] (closest pair that may not touch, ``None`` if there is none), pair, kind,
    points (witness points on either body, world frame [m]), collisions, collision_free,
    required [m] (the task's ``margins.clearance``), summary (one line), notes (on pairs set
    up automatically). ``extra``: ``by_kind``, ``contact_depth``, ``auto_pairs``."""

    ran: bool = False
    reason: Optional[str] = None
    min_distance: Optional[float] = None
    pair: Optional[Tuple[str, ...]] = None
    kind: Optional[str] = None
    points: Optional[tuple] = None
    collisions: Tuple[Collision, ...] = ()
    collision_free: Optional[bool] = None
    required: Optional[float] = None
    summary: Optional[str] = None
    notes: Tuple[str, ...] = ()
    extra: Mapping = field(default_factory=dict, repr=False)
    key_order: Optional[tuple] = field(default=None, repr=False)
    _READ: ClassVar[dict] = {"ran": bool, "reason": str, "min_distance": float, "pair": _strs, "kind": str,
                             "points": lambda p: tuple(_num(x) for x in p),
                             "collisions": lambda cs: tuple(Collision.from_dict(c) for c in cs),
                             "collision_free": bool, "required": float, "summary": str, "notes": _strs}

    def problems(self) -> list:
        """The state problems of the check: each pair in collision, else a too-close pair."""
        if not self.ran:
            return []
        out = [f"collision: {c.pair[0]} / {c.pair[1]} ({c.kind}) {1e3 * c.distance:.1f} mm" for c in self.collisions]
        d = self.min_distance
        if not self.collisions and d is not None:
            if self.required is None:
                raise ValueError("a clearance summary with a min_distance needs its required clearance")
            if d < self.required:
                pair = self.pair or ("?", "?")
                out.append(f"clearance: {pair[0]} / {pair[1]} ({self.kind}) {1e3 * d:.1f} mm "
                           f"< required {1e3 * self.required:.1f} mm")
        return out


@dataclass(frozen=True)
class NonlinearSummary(_Record):
    """The nonlinear static check of ``verify`` (:meth:`~wrenchplan.verification.static_check.NonlinearCheck.record`).

    Attributes: passed, min_slack [unit] (least-effort closure, every point), unit,
    min_slack_by_kind (``{"torque": [N m], "contact": [N]}``), min_slack_by_group
    (``{"torque [N m]": x, ...}``), controller_min_slack [controller_unit] (the PI closure),
    linear_prediction_min_slack(_by_group) (the linear map at the same points), failures
    (text per failing point). ``extra``: ``binding``, ``linear_prediction``, ``points``."""

    passed: bool = False
    min_slack: Optional[float] = None
    unit: Optional[str] = None
    min_slack_by_kind: Optional[dict] = None
    min_slack_by_group: Optional[dict] = None
    controller_min_slack: Optional[float] = None
    controller_unit: Optional[str] = None
    linear_prediction_min_slack: Optional[float] = None
    linear_prediction_min_slack_by_group: Optional[dict] = None
    failures: Tuple[str, ...] = ()
    extra: Mapping = field(default_factory=dict, repr=False)
    key_order: Optional[tuple] = field(default=None, repr=False)
    _READ: ClassVar[dict] = {"passed": bool, "min_slack": float, "unit": str, "min_slack_by_kind": _num_map,
                             "min_slack_by_group": _num_map, "controller_min_slack": float, "controller_unit": str,
                             "linear_prediction_min_slack": float, "linear_prediction_min_slack_by_group": _num_map,
                             "failures": _strs}


@dataclass(frozen=True)
class DynamicSummary(_Record):
    """The closed-loop simulation of ``verify --simulate`` (:func:`~wrenchplan.verification.run.dynamic_record`).

    Attributes: passed, ran (``False``: could not run; ``failures`` says why), max_slip_mm
    [mm], rms_error / max_error (tool-force error per task row [rms_error_units]), error_unit,
    peak_torque_utilization (``max |tau - mid| / tau_lim``, 1 = at the limit), time_in_slip
    [s], time_separated [s], max_base_deflection (``max |q_f|`` [rad]), diverged,
    contact_slack_loss [``extra["contact_slack_loss_unit"]``], failures, and the clearance
    along the motion: min_clearance [m], clearance_pair, clearance_time [s], clearance_note."""

    passed: bool = False
    ran: Optional[bool] = None
    max_slip_mm: Optional[float] = None
    rms_error: Any = None
    max_error: Any = None
    rms_error_units: Optional[Tuple[str, ...]] = None
    error_unit: Optional[str] = None
    peak_torque_utilization: Optional[float] = None
    time_in_slip: Optional[float] = None
    time_separated: Optional[float] = None
    max_base_deflection: Any = None
    diverged: Optional[bool] = None
    contact_slack_loss: Optional[float] = None
    failures: Tuple[str, ...] = ()
    min_clearance: Optional[float] = None
    clearance_pair: Optional[Tuple[str, ...]] = None
    clearance_time: Optional[float] = None
    clearance_note: Optional[str] = None
    extra: Mapping = field(default_factory=dict, repr=False)
    key_order: Optional[tuple] = field(default=None, repr=False)
    _READ: ClassVar[dict] = {"passed": bool, "ran": bool, "max_slip_mm": float, "rms_error": _num, "max_error": _num,
                             "rms_error_units": _strs, "error_unit": str, "peak_torque_utilization": float,
                             "time_in_slip": float, "time_separated": float, "max_base_deflection": _num,
                             "diverged": bool, "contact_slack_loss": float, "failures": _strs,
                             "min_clearance": float, "clearance_pair": _strs, "clearance_time": float,
                             "clearance_note": str}


def _record(cls, value):
    return None if value is None else cls.from_dict(value)
