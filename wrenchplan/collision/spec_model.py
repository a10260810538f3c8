"""The collision model a robot spec asks for: its declared pairs disabled, or, for a spec that
declares none, the pairs of the automatic set-up (:mod:`.setup`, cached on disk per model by
:mod:`wrenchplan.io.setup_cache`), and the check of its contact frames (:mod:`.tool_frames`).

Wiring::

    cm = collision_model_for_spec(robot, environment, clearance=0.02)
    cm.setup              # the CollisionSetup applied, or None (declared pairs, auto_pairs: false)
    setup_note(cm.setup, robot.spec)   # the verdict's note on it
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from ..io.setup_cache import cached_setup, setup_key
from .capsule_fit import fit_tags
from .geometry import load_collision_geometry
from .model import DEFAULT_CONTACT_DEPTH, CollisionModel
from .setup import (ALWAYS_FRACTION, DEFAULT_MARGIN, DEFAULT_SAMPLES, DEFAULT_SEED, SETUP_VERSION, CollisionSetup,
                    agreement, classify_pairs)
from .tool_frames import ToolFrameWarning, check_tool_frames

log = logging.getLogger("wrenchplan")
_WARNED = set()  # (URDF hash, message) of the tool-frame warnings logged in this process


def collision_setup(robot, geoms: Sequence, margin: float = DEFAULT_MARGIN, samples: int = DEFAULT_SAMPLES,
                    seed: int = DEFAULT_SEED, always_fraction: float = ALWAYS_FRACTION,
                    bare: Optional[CollisionModel] = None) -> CollisionSetup:
    """The automatic classification of a :class:`~wrenchplan.model.RobotModel`'s link pairs by
    its collision ``geoms`` (:func:`.setup.classify_pairs`), through the disk cache (keyed by
    the URDF text, the joint limits and the parameters). ``bare``: a collision model of
    ``geoms`` without disabled pairs, if the caller has one."""
    key = setup_key(robot.urdf_text, robot.q_lower, robot.q_upper, samples, seed, margin, always_fraction,
                    (f"setup {SETUP_VERSION}",) + fit_tags())

    def compute() -> dict:
        cm = bare if bare is not None else CollisionModel(robot.model, geoms)
        return classify_pairs(cm, geoms, robot.neutral(), robot.q_lower, robot.q_upper, samples, seed, margin,
                              always_fraction).to_dict()

    doc, hit = cached_setup(key, compute)
    return CollisionSetup.from_dict(doc, cached=hit)


def setup_note(setup: Optional[CollisionSetup], spec) -> Optional[str]:
    """The verdict's note on an automatic set-up (``None`` without one)."""
    if setup is None:
        return None
    return (f"collision pairs set up automatically (no SRDF declared): {setup.summary()}; "
            f"`wrenchplan robot {spec.source} --write-srdf FILE` writes them")


def log_tool_frames(robot, warnings_: Sequence[ToolFrameWarning]) -> None:
    """Log each tool-frame warning once per process and model."""
    for w in warnings_:
        key = (hash(robot.urdf_text), w.message())
        if key not in _WARNED:
            _WARNED.add(key)
            log.warning("%s: %s", robot.spec.name, w.message())


def collision_model_for_spec(robot, environment=None, clearance: float = DEFAULT_MARGIN,
                             contact_depth: float = DEFAULT_CONTACT_DEPTH) -> CollisionModel:
    """The :class:`~wrenchplan.collision.CollisionModel` of ``robot`` in ``environment`` with the
    spec's pairs disabled (``spec.disabled_pairs``), plus, when the spec declares none and does
    not opt out (:attr:`~wrenchplan.spec.robot_spec.RobotSpec.uses_auto_pairs`), the Always and
    Never pairs of the automatic set-up with margin ``clearance`` [m] (in :attr:`setup`). The
    support and task frames are checked against their hands (a logged warning each)."""
    geoms, reason = load_collision_geometry(robot)
    if reason:
        warnings.warn(f"{robot.spec.name}: {reason}; the clearance check cannot run", stacklevel=2)
    pairs: Tuple = tuple(robot.spec.disabled_pairs)
    setup = None
    if geoms and robot.spec.uses_auto_pairs:
        setup = collision_setup(robot, geoms, margin=clearance)
        pairs = pairs + setup.disabled_pairs
    cm = CollisionModel(robot.model, geoms, environment, robot.support_frame, robot.task_frame, pairs,
                        contact_depth, reason)
    cm.setup = setup
    if cm.ran:
        log_tool_frames(robot, check_tool_frames(robot, geoms, cm.fits, clearance))
    return cm


@dataclass(frozen=True)
class CollisionSummary:
    """What ``wrenchplan robot`` reports on a robot's collision pairs.

    Attributes:
        setup: the automatic classification (``None`` without collision geometry).
        in_use: which pairs a solve disables: ``declared`` (the spec's), ``automatic`` (the
            classification's), ``none`` (``auto_pairs: false``: every non-adjacent pair is
            checked) or ``no geometry``.
        declared: the spec's declared pairs (``spec.disabled_pairs``).
        agreement: the classification against the declared pairs (:func:`.setup.agreement`).
        tool_frames: the contact frames too close to their hands (:mod:`.tool_frames`).
        seconds: time of the classification [s] (0 when read from the cache).
    """

    setup: Optional[CollisionSetup]
    in_use: str
    declared: Tuple[Tuple[str, str], ...]
    agreement: Optional[dict]
    tool_frames: Tuple[ToolFrameWarning, ...]
    seconds: float

    def to_dict(self) -> dict:
        return {"geometry": "capsules", "in_use": self.in_use, "declared_pairs": len(self.declared),
                "setup": None if self.setup is None else self.setup.to_dict(),
                "cached": None if self.setup is None else self.setup.cached, "seconds": self.seconds,
                "agreement_with_declared": self.agreement, "tool_frames": [w.to_dict() for w in self.tool_frames]}


def collision_summary(robot, clearance: float = DEFAULT_MARGIN, samples: int = DEFAULT_SAMPLES,
                      seed: int = DEFAULT_SEED) -> CollisionSummary:
    """The automatic classification of ``robot``'s pairs, what a solve uses, and the tool-frame check."""
    spec = robot.spec
    geoms, _ = load_collision_geometry(robot)
    if not geoms:
        return CollisionSummary(None, "no geometry", tuple(spec.disabled_pairs), None, (), 0.0)
    bare = CollisionModel(robot.model, geoms)
    t0 = time.perf_counter()
    setup = collision_setup(robot, geoms, clearance, samples, seed, bare=bare)
    seconds = 0.0 if setup.cached else time.perf_counter() - t0
    declared = spec.pairs_declared or bool(spec.disabled_pairs)
    in_use = "automatic" if spec.uses_auto_pairs else "declared" if declared else "none"
    return CollisionSummary(setup, in_use, tuple(spec.disabled_pairs), agreement(setup, spec.disabled_pairs),
                            check_tool_frames(robot, geoms, bare.fits, clearance), seconds)
