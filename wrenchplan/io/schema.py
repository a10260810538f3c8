"""Validation helpers for input files: every error names the file and the dotted key."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Iterable, Mapping, Optional

import numpy as np
import yaml

from ..errors import InputError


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
