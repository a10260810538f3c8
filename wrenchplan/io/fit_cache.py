"""A cache of fitted capsules on disk, so that a new process does not refit the same meshes.

Fitting the capsules of the dual Panda costs about a second per process (Nelder-Mead on
every link mesh, :mod:`wrenchplan.collision.capsule_fit`); the CLI and every map worker
would pay it again. A fit is stored as JSON under a key that hashes everything it depends
on: the vertex array (bytes and shape), the fit's version and padding, and the numpy and
scipy versions. Floats are stored as ``float.hex`` strings, so a cached fit is the same
bits as a fresh one. One file per fit, written atomically (temporary sibling, then
``os.replace``); an unreadable or malformed entry is ignored and refitted, and a cache
folder that cannot be written is skipped (the fit is then only kept in the process).

Folder: ``$WRENCHPLAN_CACHE`` if set, else ``$XDG_CACHE_HOME/wrenchplan`` or
``~/.cache/wrenchplan``; ``WRENCHPLAN_CACHE=off`` turns the disk cache off.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

log = logging.getLogger("wrenchplan")

ENV = "WRENCHPLAN_CACHE"


def cache_dir() -> Optional[Path]:
    """The cache folder, or ``None`` when the disk cache is off."""
    value = os.environ.get(ENV)
    if value is not None:
        return None if value.strip().lower() in ("", "off", "0", "no", "false") else Path(value).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "wrenchplan"


def fit_key(vertices: np.ndarray, tags: Sequence[str]) -> str:
    """SHA-256 of the vertex array (bytes, shape) and ``tags`` (versions, padding)."""
    V = np.ascontiguousarray(vertices, dtype=float)
    h = hashlib.sha256()
    h.update(repr((V.shape, tuple(tags))).encode())
    h.update(V.tobytes())
    return h.hexdigest()


def _encode(values: Sequence[float]) -> list:
    return [float(v).hex() for v in values]


def _decode(values, n: int) -> np.ndarray:
    out = np.array([float.fromhex(v) for v in values], dtype=float)
    if out.shape != (n,) or not np.all(np.isfinite(out)):
        raise ValueError("bad entry")
    return out


def load_fit(key: str, folder: Optional[Path]) -> Optional[tuple]:
    """``(a, b, radius)`` stored under ``key``, or ``None`` (missing, unreadable, malformed)."""
    if folder is None:
        return None
    path = folder / "capsules" / f"{key}.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        return _decode(doc["a"], 3), _decode(doc["b"], 3), float(_decode([doc["radius"]], 1)[0])
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        log.debug("capsule cache: ignoring %s (%s)", path, exc)
        return None


def store_fit(key: str, folder: Optional[Path], a: np.ndarray, b: np.ndarray, radius: float) -> None:
    """Write the fit under ``key`` atomically; a folder that cannot be written is skipped."""
    if folder is None:
        return
    target = folder / "capsules"
    tmp = None
    try:
        target.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{key}.", suffix=".tmp", dir=target)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump({"a": _encode(a), "b": _encode(b), "radius": float(radius).hex()}, fh)
        os.replace(tmp, target / f"{key}.json")
        tmp = None
    except OSError as exc:
        log.debug("capsule cache: cannot write to %s (%s)", target, exc)
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


def cached_fit(vertices: np.ndarray, tags: Sequence[str], fit: Callable[[np.ndarray], tuple]) -> tuple:
    """``fit(vertices) -> (a, b, radius)`` through the disk cache."""
    folder = cache_dir()
    key = fit_key(vertices, tags)
    hit = load_fit(key, folder)
    if hit is not None:
        return hit
    a, b, r = fit(vertices)
    store_fit(key, folder, a, b, r)
    return a, b, r
