"""Where the plan meets the collision model (issue 12): one cached
:class:`~wrenchplan.collision.CollisionModel` per robot model and environment, and the
clearance summary that joins the verdict.

The collision model is built once per (robot model, task environment, disabled pairs,
clearance when the pairs are set up automatically) in a process (fitting the capsules costs
seconds; afterwards a capsule evaluation costs about 0.1 ms and the mesh check about 40 ms).
A spec that declares no collision pairs gets the automatic set-up
(:func:`~wrenchplan.collision.spec_model.collision_model_for_spec`), and the verdict a note
on what it disabled.
"""

from __future__ import annotations

import hashlib
import pickle
import warnings
import weakref
from typing import Optional

import numpy as np

from ..verdict import ClearanceSummary

_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def collision_model(model, task):
    """The collision model of ``model`` in ``task.environment`` (``None`` without an environment)."""
    if task.environment is None:
        return None
    pairs = tuple(getattr(model.spec, "disabled_pairs", ()))
    auto = getattr(model.spec, "uses_auto_pairs", False)
    what = (task.environment, pairs) + ((float(task.margins.clearance),) if auto else ())
    key = hashlib.sha256(pickle.dumps(what)).hexdigest()
    per_model = _CACHE.setdefault(model, {})
    if key not in per_model:
        from .spec_model import collision_model_for_spec

        # the "no collision geometry" warning reaches the user as the verdict's note (tables,
        # solution.json, report), tied to the result, not as a stray line on stderr
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            per_model[key] = collision_model_for_spec(model, task.environment, float(task.margins.clearance))
    return per_model[key]


def clearance_summary(model, task, q: np.ndarray) -> Optional[ClearanceSummary]:
    """The mesh-level clearance of ``q`` as the verdict stores it (a
    :class:`~wrenchplan.verdict.ClearanceSummary`, its stored keys in this order): the
    :class:`~wrenchplan.collision.ClearanceReport` fields plus ``required`` [m] (the task's
    ``margins.clearance``); ``None`` when the task has no environment. With automatically set-up
    pairs also ``auto_pairs`` (the disabled pairs, their reason and fraction of samples in
    collision) and ``notes`` (the verdict's note on them)."""
    cm = collision_model(model, task)
    if cm is None:
        return None
    rep = cm.mesh_report(np.asarray(q, dtype=float))
    out = rep.to_dict()
    out["required"] = float(task.margins.clearance)
    out["summary"] = rep.summary()
    if cm.setup is not None:
        from .setup import ALWAYS, NEVER
        from .spec_model import setup_note

        s = cm.setup
        out["auto_pairs"] = {"samples": s.samples, "seed": s.seed, "margin": s.margin, "counts": s.counts(),
                             "disabled": [{"pair": [p.link1, p.link2], "reason": p.reason,
                                           "in_collision": p.in_collision} for p in s.pairs
                                          if p.reason in (ALWAYS, NEVER)]}
        out["notes"] = [setup_note(s, model.spec)]
    return ClearanceSummary.from_dict(out)
