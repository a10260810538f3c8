"""The grid of a feasibility map: ``--vary KEY=START:STOP:STEP`` axes over a task mapping.

A key is a dotted path into the task file's mapping (``task.position.y``,
``support.point.x``, ``contact.mu``, ``margins.torque``); a list element is addressed by an
integer (``wrench_set.deltas.1.0``) or, for a 3-vector, by the axis name ``x``/``y``/``z``.
``wrench_set.scale`` is a virtual key: a factor on every size of the wrench set (nominal,
deltas, vertices, half_widths, max_push, tangential, samples), i.e. ``W_e^d -> s W_e^d``.

The values of an axis are ``START, START + STEP, ...`` up to ``STOP`` inclusive (within
1e-9 of a step). Every error is an :class:`~wrenchplan.errors.InputError` naming the key.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Iterator, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..errors import InputError

AXIS_NAMES = {"x": 0, "y": 1, "z": 2}
SCALE_KEY = "wrench_set.scale"
SCALED_FIELDS = ("nominal", "deltas", "vertices", "half_widths", "max_push", "tangential", "samples")
DEFAULT_MAX_POINTS = 2000


@dataclass(frozen=True)
class Axis:
    """One varied key and its values (the coordinate of one map dimension)."""

    key: str
    values: Tuple[float, ...]

    @property
    def name(self) -> str:
        """The dimension name in the Dataset (the dotted key)."""
        return self.key


@dataclass(frozen=True)
class Grid:
    """The Cartesian product of the axes; points are numbered in C (row-major) order."""

    axes: Tuple[Axis, ...]

    @property
    def shape(self) -> Tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def index(self, flat: int) -> Tuple[int, ...]:
        return tuple(int(i) for i in np.unravel_index(flat, self.shape))

    def flat(self, index: Sequence[int]) -> int:
        return int(np.ravel_multi_index(tuple(index), self.shape))

    def overrides(self, flat: int) -> dict:
        """``{key: value}`` of point ``flat``."""
        return {a.key: a.values[i] for a, i in zip(self.axes, self.index(flat))}

    def parent(self, flat: int) -> Optional[int]:
        """The neighbour a point is warm-started from: the last non-zero grid coordinate
        decremented (a comb from point 0: rows along the last axis, the first column along
        the others), ``None`` for point 0. Fixed, so a warm-started map is deterministic
        whatever the order in which workers finish."""
        idx = list(self.index(flat))
        for k in range(len(idx) - 1, -1, -1):
            if idx[k] > 0:
                idx[k] -= 1
                return self.flat(idx)
        return None

    def points(self) -> Iterator[int]:
        return iter(range(self.size))

    def to_dict(self) -> dict:
        return {"axes": [{"key": a.key, "values": list(a.values)} for a in self.axes]}


def parse_vary(text: str) -> Tuple[str, float, float, float]:
    """``KEY=START:STOP:STEP`` -> ``(key, start, stop, step)``."""
    key, sep, rng = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError(f"--vary must be KEY=START:STOP:STEP, got '{text}'")
    parts = rng.split(":")
    if len(parts) != 3:
        raise InputError(f"range must be START:STOP:STEP, got '{rng}'", key=key)
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"range must be three numbers START:STOP:STEP, got '{rng}'", key=key) from None
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise InputError(f"range must be finite, got '{rng}'", key=key)
    if step <= 0:
        raise InputError(f"STEP must be > 0, got {step:g}", key=key)
    if stop < start:
        raise InputError(f"reversed range: STOP {stop:g} < START {start:g}", key=key)
    if stop == start:
        raise InputError(f"empty range: START = STOP = {start:g}", key=key)
    return key, start, stop, step


def axis_count(start: float, stop: float, step: float) -> float:
    """How many values ``START:STOP:STEP`` has (a float: ``inf`` when it overflows)."""
    span = (stop - start) / step
    return math.floor(span + 1e-9) + 1.0 if math.isfinite(span) else math.inf


def axis_values(start: float, stop: float, step: float) -> Tuple[float, ...]:
    n = int(axis_count(start, stop, step))
    return tuple(float(round(start + k * step, 12)) for k in range(n))


def element_of(mapping: Mapping, key: str) -> tuple:
    """What a dotted key points at, as a path of mapping keys and list indices with negative
    indices and ``x``/``y``/``z`` resolved: ``task.position.2``, ``task.position.z`` and
    ``task.position.-1`` are one element (``check_key`` has passed)."""
    if key == SCALE_KEY:
        return (key,)
    node, path = mapping, []
    for part in _split(key):
        i = _index(node, part)
        if isinstance(node, list):
            i %= len(node)
        path.append(i)
        node = node[i]
    return tuple(path)


def _split(key: str) -> list:
    return [p for p in key.split(".")]


def _child(node, part: str, key: str, file, walked: str):
    """One step of a dotted key into a mapping or a list."""
    if isinstance(node, Mapping):
        if part not in node:
            raise InputError("unknown key (not in the task file)", file, key,
                             sorted(f"{walked}{k}" for k in node))
        return node[part]
    if isinstance(node, list):
        i = AXIS_NAMES.get(part) if part in AXIS_NAMES and len(node) == 3 else None
        if i is None:
            try:
                i = int(part)
            except ValueError:
                raise InputError(f"'{part}' is not a list index (an integer, or x/y/z for a 3-vector)",
                                 file, key) from None
        if not -len(node) <= i < len(node):
            raise InputError(f"index {i} out of range (length {len(node)})", file, key)
        return node[i]
    raise InputError(f"'{walked.rstrip('.')}' is a number, not a mapping or list", file, key)


def _index(node, part: str) -> object:
    if isinstance(node, list):
        return AXIS_NAMES[part] if part in AXIS_NAMES and len(node) == 3 else int(part)
    return part


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_key(mapping: Mapping, key: str, file=None) -> None:
    """Raise :class:`InputError` unless ``key`` names one number of ``mapping``."""
    if key == SCALE_KEY:
        if not isinstance(mapping.get("wrench_set"), Mapping):
            raise InputError("the task has no wrench_set mapping to scale", file, key)
        return
    node, walked = mapping, ""
    for part in _split(key):
        node = _child(node, part, key, file, walked)
        walked += part + "."
    if not _is_number(node):
        raise InputError(f"not a numeric key (its value is {type(node).__name__}: {str(node)[:40]})", file, key)


def _scale(value, factor: float):
    if isinstance(value, list):
        return [_scale(v, factor) for v in value]
    return value * factor if _is_number(value) else value


def apply_overrides(mapping: Mapping, overrides: Mapping[str, float]) -> dict:
    """A deep copy of the task mapping with every ``{dotted key: value}`` set."""
    data = copy.deepcopy(dict(mapping))
    for key, value in overrides.items():
        if key == SCALE_KEY:
            ws = data["wrench_set"]
            for name in SCALED_FIELDS:
                if name in ws:
                    ws[name] = _scale(ws[name], float(value))
            continue
        parts = _split(key)
        node = data
        for part in parts[:-1]:
            node = node[_index(node, part)]
        node[_index(node, parts[-1])] = float(value)
    return data


def build_grid(mapping: Mapping, varies: Sequence[str], file=None, max_points: int = DEFAULT_MAX_POINTS) -> Grid:
    """Parse the ``--vary`` options against the task mapping (keys checked, size limited)."""
    if not varies:
        raise InputError("give at least one --vary KEY=START:STOP:STEP")
    parsed = [parse_vary(text) for text in varies]
    counts, elements = [], {}
    for key, start, stop, step in parsed:
        check_key(mapping, key, file)
        element = element_of(mapping, key)
        if element in elements:
            same = "" if elements[element] == key else f" (as '{elements[element]}')"
            raise InputError(f"varied twice{same}", key=key)
        elements[element] = key
        counts.append((key, axis_count(start, stop, step)))
    size = math.prod(n for _, n in counts)
    if size > max_points:  # before the values are made: a tiny STEP would take for ever
        shape = " x ".join(f"{n:.0f}" if math.isfinite(n) else "inf" for _, n in counts)
        big = max(counts, key=lambda c: c[1])[0]
        raise InputError(f"grid of {size:.0f} points ({shape}) is over --max-points {max_points}; "
                         f"use a larger STEP", key=big)
    return Grid(tuple(Axis(key, axis_values(start, stop, step)) for key, start, stop, step in parsed))
