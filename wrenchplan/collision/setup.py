"""Which robot link pairs need a collision check: the set-up MoveIt's Setup Assistant does,
for a robot whose spec declares no pairs (issue 21, item 3).

Configurations are sampled uniformly within the joint limits the planner uses (seeded, so the
classification is deterministic) and every link pair's distance is taken in each, by the
**fitted capsules**: the bodies of the optimiser's clearance rows and the IK's repulsion
(:meth:`~wrenchplan.collision.CollisionModel.capsule_distances`), so a pair is classified by
what the solver would have to keep apart. A link pair's distance is the least over its
geometry pairs. With the margin ``m`` (the task's clearance, default 0.02 m):

* **Adjacent**: the links are on one rigid body or joined by one moving joint (never checked,
  :func:`~wrenchplan.collision.pairs.adjacent`);
* **Always** (a designed overlap): closer than ``m`` at the neutral configuration and in at
  least 95 % of the samples. For the planner a pair within the clearance is violated, so a
  pair that is always within it (the UR5's ``base_link``/``upper_arm_link`` overlap by 3 mm;
  its ``wrist_1_link``/``wrist_3_link`` capsules are always 11 mm apart) would make every
  configuration infeasible and keep the IK's repulsion pushing: disabled;
* **Never**: never closer than ``m`` in any sample (the neutral one included), for links on one
  chain of the tree; links on different branches (two arms) only when never closer than
  :data:`CROSS_BRANCH_FACTOR` ``m``: disabled;
* checked: the rest.

A sampled classification can miss a rare close approach of a "Never" pair: 5000 samples
give a pair that comes within ``m`` in 0.1 % of the configuration space a 99.3 % chance of
being caught. A pair disabled here is checked neither by the optimiser nor by the meshes.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..model import joint_path
from .pairs import ROBOT_ROBOT, adjacent

ADJACENT, ALWAYS, NEVER, CHECKED = "Adjacent", "Always", "Never", "checked"
REASONS = (ADJACENT, ALWAYS, NEVER)  # the SRDF ``reason`` of the disabled classes
DEFAULT_SAMPLES = 5000
DEFAULT_SEED = 0
DEFAULT_MARGIN = 0.02  # [m], the default of a task's margins.clearance
ALWAYS_FRACTION = 0.95
#: links on different branches of the tree (two arms, an arm and the other arm's base) are
#: "Never" only when never closer than this many margins: their relative pose is the product of
#: both branches' joints, sampled far more sparsely than one chain's (the dual UR5's end links
#: came no closer than 56 mm in 5000 samples, yet two arms sharing a workspace can meet)
CROSS_BRANCH_FACTOR = 10.0
#: changes whenever the classification would give another result (invalidates the disk cache)
SETUP_VERSION = "2"


@dataclass(frozen=True)
class LinkPairClass:
    """The class of one robot link pair.

    Attributes:
        link1, link2: the link names (in the order of the geometry objects).
        reason: ``Adjacent``, ``Always``, ``Never`` (disabled) or ``checked``.
        in_collision: fraction of the samples with capsule distance <= 0 (``None`` for adjacent).
        within_margin: fraction of the samples closer than the margin (``None`` for adjacent).
        min_distance: least capsule distance over the samples [m] (``None`` for adjacent).
        at_neutral: capsule distance at the neutral configuration [m] (``None`` for adjacent).
    """

    link1: str
    link2: str
    reason: str
    in_collision: Optional[float] = None
    within_margin: Optional[float] = None
    min_distance: Optional[float] = None
    at_neutral: Optional[float] = None

    @property
    def disabled(self) -> bool:
        return self.reason != CHECKED

    def to_dict(self) -> dict:
        out = {"link1": self.link1, "link2": self.link2, "reason": self.reason}
        if self.reason != ADJACENT:
            out.update(in_collision=self.in_collision, within_margin=self.within_margin,
                       min_distance=self.min_distance, at_neutral=self.at_neutral)
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "LinkPairClass":
        values = [None if d.get(k) is None else float(d[k])
                  for k in ("in_collision", "within_margin", "min_distance", "at_neutral")]
        return cls(str(d["link1"]), str(d["link2"]), str(d["reason"]), *values)


@dataclass(frozen=True)
class CollisionSetup:
    """The classification of every robot link pair that has collision geometry on both sides.

    Attributes:
        pairs: one :class:`LinkPairClass` per link pair, adjacent ones first.
        samples: number of sampled configurations.
        seed: the sampler's seed.
        margin: the distance below which a pair counts as close [m].
        always_fraction: the fraction of close samples that makes a designed overlap.
        cached: read from the disk cache (not serialised).
    """

    pairs: Tuple[LinkPairClass, ...]
    samples: int
    seed: int
    margin: float
    always_fraction: float = ALWAYS_FRACTION
    cached: bool = field(default=False, compare=False)

    def of(self, reason: str) -> Tuple[LinkPairClass, ...]:
        return tuple(p for p in self.pairs if p.reason == reason)

    @property
    def disabled_pairs(self) -> Tuple[Tuple[str, str], ...]:
        """The link pairs the classification adds to the disabled ones (Always and Never)."""
        return tuple((p.link1, p.link2) for p in self.pairs if p.reason in (ALWAYS, NEVER))

    def counts(self) -> Dict[str, int]:
        return {r: len(self.of(r)) for r in (ADJACENT, ALWAYS, NEVER, CHECKED)}

    def summary(self) -> str:
        """``2 designed overlaps, 7 never within 20 mm disabled`` (the verdict note's middle)."""
        c = self.counts()
        return (f"{c[ALWAYS]} designed overlap{'s' * (c[ALWAYS] != 1)}, {c[NEVER]} never within "
                f"{1e3 * self.margin:g} mm disabled")

    def to_dict(self) -> dict:
        return {"geometry": "capsules", "samples": self.samples, "seed": self.seed, "margin": self.margin,
                "always_fraction": self.always_fraction, "counts": self.counts(),
                "pairs": [p.to_dict() for p in self.pairs]}

    @classmethod
    def from_dict(cls, d: dict, cached: bool = False) -> "CollisionSetup":
        return cls(tuple(LinkPairClass.from_dict(p) for p in d["pairs"]), int(d["samples"]), int(d["seed"]),
                   float(d["margin"]), float(d["always_fraction"]), cached)

    def as_cached(self) -> "CollisionSetup":
        return replace(self, cached=True)


def sample_configurations(q_lower: np.ndarray, q_upper: np.ndarray, n: int, seed: int) -> np.ndarray:
    """``n`` configurations (n, nq) uniform in ``[q_lower, q_upper]`` (an infinite bound taken
    as +/- pi), from ``numpy.random.default_rng(seed)``."""
    lo = np.where(np.isfinite(q_lower), q_lower, -np.pi)
    hi = np.where(np.isfinite(q_upper), q_upper, np.pi)
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, len(lo)))


def one_chain(model, a: str, b: str) -> bool:
    """Are links ``a`` and ``b`` on one chain of the kinematic tree (one's joint an ancestor of,
    or the same as, the other's)?"""
    ja, jb = model.frames[model.getFrameId(a)].parentJoint, model.frames[model.getFrameId(b)].parentJoint
    return ja in (0, *joint_path(model, jb)) or jb in (0, *joint_path(model, ja))


def adjacent_link_pairs(model, geoms: Sequence) -> List[Tuple[str, str]]:
    """The link pairs (with geometry on both sides) that are adjacent."""
    names = [model.frames[g.parentFrame].name for g in geoms]
    out: Dict[frozenset, Tuple[str, str]] = {}
    for i in range(len(geoms)):
        for k in range(i + 1, len(geoms)):
            key = frozenset((names[i], names[k]))
            if names[i] != names[k] and key not in out and adjacent(model, geoms[i], geoms[k]):
                out[key] = (names[i], names[k])
    return list(out.values())


def classify_pairs(cm, geoms: Sequence, q_neutral: np.ndarray, q_lower: np.ndarray, q_upper: np.ndarray,
                   samples: int = DEFAULT_SAMPLES, seed: int = DEFAULT_SEED, margin: float = DEFAULT_MARGIN,
                   always_fraction: float = ALWAYS_FRACTION) -> CollisionSetup:
    """Classify the robot link pairs (see the module docstring).

    Args:
        cm: a :class:`~wrenchplan.collision.CollisionModel` of the robot built from ``geoms``
            with no pair disabled (its robot-robot pairs are all non-adjacent geometry pairs).
        q_neutral: the neutral configuration (the "Default" state).
        q_lower, q_upper: the joint limits the planner uses.
        samples, seed: how many configurations, and the seed of their sampler.
        margin: the distance below which a pair is close [m].
        always_fraction: the fraction of close samples that makes a designed overlap.
    """
    rr = [k for k, p in enumerate(cm.pairs) if p.kind == ROBOT_ROBOT]
    keys: Dict[frozenset, int] = {}
    names: List[Tuple[str, str]] = []
    column = np.empty(len(rr), dtype=int)
    for c, k in enumerate(rr):
        p = cm.pairs[k]
        key = frozenset((p.name_a, p.name_b))
        if key not in keys:
            keys[key] = len(names)
            names.append((p.name_a, p.name_b))
        column[c] = keys[key]
    order = np.argsort(column, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(column[order]) != 0]) if len(rr) else np.zeros(0, dtype=int)
    rr = np.asarray(rr, dtype=int)[order]

    def link_distances(q: np.ndarray) -> np.ndarray:  # least distance per link pair [m]
        return np.minimum.reduceat(cm.capsule_distances(q)[rr], starts) if len(rr) else np.zeros(0)

    neutral = link_distances(q_neutral)
    lowest = neutral.copy()
    hits = np.zeros(len(names))
    close = np.zeros(len(names))
    for q in sample_configurations(q_lower, q_upper, samples, seed):
        d = link_distances(q)
        np.minimum(lowest, d, out=lowest)
        hits += d <= 0.0
        close += d < margin
    hits /= max(samples, 1)
    close /= max(samples, 1)
    out = [LinkPairClass(a, b, ADJACENT) for a, b in adjacent_link_pairs(cm.model, geoms)]
    for i, (a, b) in enumerate(names):
        if neutral[i] < margin and close[i] >= always_fraction:
            reason = ALWAYS
        elif lowest[i] >= margin * (1.0 if one_chain(cm.model, a, b) else CROSS_BRANCH_FACTOR):
            reason = NEVER
        else:
            reason = CHECKED
        out.append(LinkPairClass(a, b, reason, float(hits[i]), float(close[i]), float(lowest[i]), float(neutral[i])))
    return CollisionSetup(tuple(out), int(samples), int(seed), float(margin), float(always_fraction))


def agreement(setup: CollisionSetup, declared: Sequence[Tuple[str, str]]) -> Optional[dict]:
    """How the classification compares with declared pairs (an SRDF's), over the non-adjacent
    link pairs both know: ``both`` disabled, ``only_auto``, ``only_declared`` (link-name pairs),
    ``checked_by_both`` and the fraction that agree; ``None`` without declared pairs."""
    if not declared:
        return None
    off = {frozenset(p) for p in declared}
    both, only_auto, only_declared, checked = [], [], [], 0
    for p in setup.pairs:
        if p.reason == ADJACENT:
            continue
        row = [p.link1, p.link2, p.reason]
        declared_off, auto_off = frozenset((p.link1, p.link2)) in off, p.reason in (ALWAYS, NEVER)
        if declared_off and auto_off:
            both.append(row)
        elif auto_off:
            only_auto.append(row)
        elif declared_off:
            only_declared.append(row)
        else:
            checked += 1
    n = len(both) + len(only_auto) + len(only_declared) + checked
    return {"pairs": n, "both": both, "only_auto": only_auto, "only_declared": only_declared,
            "checked_by_both": checked, "agree": (len(both) + checked) / n if n else 1.0}
