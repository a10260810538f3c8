"""Validation helpers for input files: every error names the file and the dotted key."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional

import numpy as np
import yaml

from ..errors import InputError


LABEL_RULE = ("1-64 characters from A-Z a-z 0-9 _ - . +, starting with a letter or a digit "
              "(a name is a label and the name of its default output folder, never a path)")
_LABEL = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")


def is_label(text: str, limit: int = 64) -> bool:
    """Whether ``text`` is a safe name: one path component of :data:`LABEL_RULE`'s characters
    (no ``/``, no ``..``, not empty, not hidden, not absolute), at most ``limit`` long."""
    return isinstance(text, str) and len(text) <= limit and _LABEL.fullmatch(text) is not None


def label_from_stem(stem: str) -> str:
    """A safe name made from a file's stem (the default when a file has no ``name:``):
    characters outside the rule become ``_``, leading dots and dashes go, at most 64."""
    text = re.sub(r"[^A-Za-z0-9_.+-]", "_", stem).lstrip("._-+")[:64]
    return text if is_label(text) else "unnamed"


def load_mapping(path: Path) -> dict:
    """Read a YAML (or JSON) file whose top level is a mapping."""
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", path)
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        data = json.loads(text) if path.suffix.lower() == ".json" else yaml.safe_load(text)
    except (yaml.YAMLError, json.JSONDecodeError) as exc:
        first = str(exc).strip().splitlines()
        raise InputError("malformed file: " + " ".join(s.strip() for s in first[:3]), path) from None
    if not isinstance(data, dict):
        raise InputError("top level must be a mapping of keys", path)
    return data


class Section:
    """A mapping read from ``file`` at ``prefix``; tracks which keys were used."""

    def __init__(self, data: Any, file: Path, prefix: str = "") -> None:
        if not isinstance(data, Mapping):
            raise InputError("must be a mapping", file, prefix or None)
        self.data = dict(data)
        self.file = file
        self.prefix = prefix

    def key(self, name: str) -> str:
        return f"{self.prefix}.{name}" if self.prefix else name

    def error(self, name: str, message: str, choices: Optional[Iterable[str]] = None) -> InputError:
        return InputError(message, self.file, self.key(name), choices)

    def allow(self, names: Iterable[str]) -> None:
        """Reject keys outside ``names``."""
        names = list(names)
        for k in self.data:
            if k not in names:
                raise InputError(f"unknown key '{k}'", self.file, self.key(str(k)), names)

    def has(self, name: str) -> bool:
        return name in self.data and self.data[name] is not None

    def raw(self, name: str, default: Any = ..., ) -> Any:
        if name not in self.data or self.data[name] is None:
            if default is ...:
                raise self.error(name, "missing required key")
            return default
        return self.data[name]

    def section(self, name: str, default: Any = ...) -> "Section":
        return Section(self.raw(name, default), self.file, self.key(name))

    def string(self, name: str, default: Any = ..., choices: Optional[Iterable[str]] = None) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str):
            raise self.error(name, f"must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(name, f"'{value}' is not valid", choices)
        return value

    def label(self, name: str = "name") -> str:
        """A name that labels outputs (task, scenario, robot): :func:`is_label` or an error
        naming the file and the key; without the key, a safe name from the file's stem."""
        if not self.has(name):
            return label_from_stem(Path(self.file).stem)
        value = self.string(name)
        if not is_label(value):
            raise self.error(name, f"{value!r} is not a valid name: use {LABEL_RULE}")
        return value

    def number(self, name: str, default: Any = ..., low: Optional[float] = None, positive: bool = False, integer: bool = False) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(name, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            raise self.error(name, f"must be finite, got {value}")
        if integer and int(value) != value:
            raise self.error(name, f"must be an integer, got {value}")
        if positive and value <= 0:
            raise self.error(name, f"must be > 0, got {value}")
        if low is not None and value < low:
            raise self.error(name, f"must be >= {low}, got {value}")
        return int(value) if integer else float(value)

    def boolean(self, name: str, default: Any = ...) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"must be true or false, got {value!r}")
        return value

    def array(self, name: str, shape: Optional[tuple] = None, default: Any = ..., unit: bool = False) -> np.ndarray:
        return to_array(self.raw(name, default), self.file, self.key(name), shape, unit)

    def strings(self, name: str, default: Any = ...) -> tuple:
        value = self.raw(name, default)
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(name, "must be a list of names")
        return tuple(value)


def to_array(value: Any, file, key: str, shape: Optional[tuple] = None, unit: bool = False) -> np.ndarray:
    """Convert to a finite float array; ``shape`` entries of ``None`` match any length."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"must be numbers, got {value!r}", file, key) from None
    if arr.dtype == object or (arr.size == 0 and shape is not None and None not in shape):
        raise InputError("must be a list of numbers", file, key)
    if shape is not None:
        ok = arr.ndim == len(shape) and all(s is None or s == a for s, a in zip(shape, arr.shape))
        if not ok:
            want = "x".join("N" if s is None else str(s) for s in shape)
            raise InputError(f"wrong shape: expected {want}, got {'x'.join(map(str, arr.shape)) or 'a scalar'}", file, key)
    if not np.all(np.isfinite(arr)):
        raise InputError("contains NaN or infinite values", file, key)
    if unit:
        norm = np.linalg.norm(arr)
        if norm < 1e-9:
            raise InputError("must be a non-zero direction", file, key)
        arr = arr / norm
    return arr
