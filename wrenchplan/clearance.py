"""Where the plan meets the collision model (issue 12): one cached
:class:`~wrenchplan.collision.CollisionModel` per robot model and environment, and the
clearance summary that joins the verdict.

The collision model is built once per (robot model, task environment, disabled pairs) in a
process (fitting the capsules costs seconds; afterwards a capsule evaluation costs about
0.1 ms and the mesh check about 40 ms).
"""

from __future__ import annotations

import hashlib
import pickle
import warnings
import weakref
from typing import Optional

import numpy as np

_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def collision_model(model, task):
    """The collision model of ``model`` in ``task.environment`` (``None`` without an environment)."""
    if task.environment is None:
        return None
    pairs = tuple(getattr(model.spec, "disabled_pairs", ()))
    key = hashlib.sha256(pickle.dumps((task.environment, pairs))).hexdigest()
    per_model = _CACHE.setdefault(model, {})
    if key not in per_model:
        from .collision import CollisionModel

        # the "no collision geometry" warning reaches the user as the verdict's note (tables,
        # solution.json, report), tied to the result, not as a stray line on stderr
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            cm = CollisionModel.from_robot(model, task.environment, disabled_pairs=pairs)
        per_model[key] = cm
    return per_model[key]


def clearance_summary(model, task, q: np.ndarray) -> Optional[dict]:
    """The mesh-level clearance of ``q`` as the verdict stores it: the
    :class:`~wrenchplan.collision.ClearanceReport` fields plus ``required`` [m] (the task's
    ``margins.clearance``); ``None`` when the task has no environment."""
    cm = collision_model(model, task)
    if cm is None:
        return None
    rep = cm.mesh_report(np.asarray(q, dtype=float))
    out = rep.to_dict()
    out["required"] = float(task.margins.clearance)
    out["summary"] = rep.summary()
    return out
