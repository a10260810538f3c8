"""The clearance of one configuration: the result of the mesh-level check."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Optional, Tuple

import numpy as np

from .pairs import CONTACT_KINDS


@dataclass(frozen=True)
class ClearanceReport:
    """Minimum distances of a configuration, by the collision meshes.

    Attributes:
        ran: ``False`` when the check could not run (no collision geometry); then ``reason``
            says why and every other field is empty. A plan must never be called clear then.
        reason: why the check did not run ("" when it ran).
        min_distance: smallest signed distance [m] over the pairs that may not touch
            (negative: penetration depth), ``inf`` when there are none.
        pair: the names ``(robot link, other link or body)`` of that pair.
        kind: its kind (``robot-robot``, ``robot-support``, ``robot-task``, ``robot-obstacle``).
        points: the witness points ``(on a, on b)`` in the world [m], for drawing.
        by_kind: ``{kind: (distance, pair)}`` for every kind present, including the allowed
            tool contacts ``support-tool`` / ``task-tool``.
        collisions: ``(kind, a, b, distance)`` of every pair in collision: a non-contact pair
            with distance <= 0, a tool contact deeper than its allowed depth.
        contact_depth: allowed depth of the tool contacts ``{kind: depth}`` [m].
    """

    ran: bool
    reason: str = ""
    min_distance: float = float("inf")
    pair: Tuple[str, str] = ("", "")
    kind: str = ""
    points: Optional[Tuple[np.ndarray, np.ndarray]] = None
    by_kind: Mapping[str, Tuple[float, Tuple[str, str]]] = field(default_factory=dict)
    collisions: Tuple[Tuple[str, str, str, float], ...] = ()
    contact_depth: Mapping[str, float] = field(default_factory=dict)

    @property
    def obstructions(self) -> Tuple[Tuple[str, str, str, float], ...]:
        """The collisions between bodies that may not touch (the tools' own contacts left out)."""
        return tuple(c for c in self.collisions if c[0] not in CONTACT_KINDS)

    @property
    def collision_free(self) -> bool:
        """The check ran and nothing penetrates (tool contacts within their allowed depth)."""
        return self.ran and not self.collisions

    def clear(self, clearance: float) -> bool:
        """Collision-free with at least ``clearance`` [m] between the bodies that may not touch."""
        return self.collision_free and self.min_distance >= clearance

    def summary(self) -> str:
        """One line for the terminal and the report."""
        if not self.ran:
            return f"clearance not checked: {self.reason}"
        if self.collisions:
            k, a, b, d = min(self.collisions, key=lambda c: c[3])
            return f"COLLISION: {a} / {b} ({k}) {1e3 * d:.1f} mm; {len(self.collisions)} pair(s) in collision"
        if self.min_distance == float("inf"):  # no pair of bodies that may not touch
            return "clear: no two bodies that may not touch can meet"
        return f"clear: min distance {1e3 * self.min_distance:.1f} mm ({self.pair[0]} / {self.pair[1]}, {self.kind})"

    def to_dict(self) -> dict:
        """JSON-ready fields (``solution.json``'s ``clearance``)."""
        return {
            "ran": self.ran, "reason": self.reason,
            "min_distance": None if not np.isfinite(self.min_distance) else float(self.min_distance),
            "pair": list(self.pair), "kind": self.kind,
            "points": None if self.points is None else [np.asarray(p).tolist() for p in self.points],
            "by_kind": {k: {"distance": float(d), "pair": list(p)} for k, (d, p) in self.by_kind.items()},
            "collisions": [{"kind": k, "pair": [a, b], "distance": float(d)} for k, a, b, d in self.collisions],
            "contact_depth": dict(self.contact_depth), "collision_free": self.collision_free,
        }
