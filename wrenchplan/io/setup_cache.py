"""A cache of automatic collision set-ups on disk (:mod:`wrenchplan.collision.setup`), so that
a robot without declared pairs is classified once, not in every process.

An entry is keyed by the SHA-256 of what the classification depends on: the URDF text the
model is built from (:func:`wrenchplan.map.store.model_sha256`'s text), the joint limits the
planner uses (float hex), the sampler (count, seed), the margin and the fraction of a designed
overlap, the classification's version and the capsule fit's tags. Stored as JSON under
``<cache folder>/pairs/<key>.json`` (the folder of :mod:`wrenchplan.io.fit_cache`:
``$WRENCHPLAN_CACHE``, ``off`` disables), written atomically; an unreadable entry is ignored
and recomputed, a folder that cannot be written is skipped.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .atomic import write_text_atomic
from .fit_cache import cache_dir

log = logging.getLogger("wrenchplan")
FOLDER = "pairs"


def setup_key(urdf_text: str, q_lower: np.ndarray, q_upper: np.ndarray, samples: int, seed: int, margin: float,
              always_fraction: float, tags: Sequence[str]) -> str:
    """SHA-256 of everything a classification depends on (see the module docstring)."""
    doc = {"urdf": hashlib.sha256(urdf_text.encode("utf-8")).hexdigest(),
           "q_lower": [float(x).hex() for x in q_lower], "q_upper": [float(x).hex() for x in q_upper],
           "samples": int(samples), "seed": int(seed), "margin": float(margin).hex(),
           "always_fraction": float(always_fraction).hex(), "tags": list(tags)}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _path(key: str, folder: Optional[Path]) -> Optional[Path]:
    return None if folder is None else folder / FOLDER / f"{key}.json"


def load_setup(key: str) -> Optional[dict]:
    """The stored set-up mapping under ``key``, or ``None`` (missing, unreadable, malformed)."""
    path = _path(key, cache_dir())
    if path is None:
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(doc, dict) or doc.get("key") != key or not isinstance(doc.get("setup"), dict):
            raise ValueError("not a set-up entry")
        return doc["setup"]
    except FileNotFoundError:
        return None
    except (OSError, ValueError, TypeError) as exc:
        log.debug("collision set-up cache: ignoring %s (%s)", path, exc)
        return None


def store_setup(key: str, setup: dict) -> None:
    """Write ``setup`` under ``key`` atomically; a folder that cannot be written is skipped."""
    path = _path(key, cache_dir())
    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, json.dumps({"key": key, "setup": setup}))
    except OSError as exc:
        log.debug("collision set-up cache: cannot write %s (%s)", path, exc)


def cached_setup(key: str, compute: Callable[[], dict]) -> tuple:
    """``(setup mapping, from_cache)``: the stored one, or ``compute()`` stored."""
    hit = load_setup(key)
    if hit is not None:
        return hit, True
    setup = compute()
    store_setup(key, setup)
    return setup, False
