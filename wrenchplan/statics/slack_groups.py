"""Constraint groups of a slack vector: one constraint kind in one unit each.

A slack row of (3.35)/(3.36) has a kind (``torque``: a joint torque bound, ``contact``: a
support row) and a unit (N m for a revolute joint's torque or a contact moment, N for a
prismatic joint's force or a contact force). Slacks are compared only within a group: the
label is the kind, split into ``<kind> force`` / ``<kind> moment`` when one kind has both
units (a 6-row grip). ``"torque [N m]"`` is a group's key in JSON (``min_slack_by_group``).
The one place that forms groups and their labels, for the verifier, the report and the CLI.
"""

from __future__ import annotations

import re
from typing import Iterable, List, Mapping, Sequence, Tuple

import numpy as np


def kind_of(name: str) -> str:
    """The kind of a constraint row by its name: ``tau[...]`` rows are ``torque``, the rest ``contact``."""
    return "torque" if str(name).startswith("tau[") else "contact"


def group_columns(kinds: Sequence[str], units: Sequence[str]) -> List[Tuple[str, str, str, List[int]]]:
    """``[(kind, label, unit, columns)]`` in order of first appearance, ``columns`` the row
    indices of the group."""
    out = []
    for kind in dict.fromkeys(kinds):
        kind_units = list(dict.fromkeys(u for k, u in zip(kinds, units) if k == kind))
        for unit in kind_units:
            cols = [j for j, (k, u) in enumerate(zip(kinds, units)) if k == kind and u == unit]
            part = "" if len(kind_units) == 1 else (" moment" if unit == "N m" else " force")
            out.append((kind, kind + part, unit, cols))
    return out


def group_key(label: str, unit: str) -> str:
    """``"torque [N m]"``."""
    return f"{label} [{unit}]"


def split_key(key: str) -> Tuple[str, str]:
    """``"torque [N m]"`` -> ``("torque", "N m")``; a key without a unit -> ``(key, "")``."""
    m = re.match(r"^(.*?)\s*\[(.*)\]$", str(key))
    return (m.group(1), m.group(2)) if m else (str(key), "")


def min_by_group(S: np.ndarray, kinds: Sequence[str], units: Sequence[str]) -> dict:
    """Smallest slack of ``S`` (``(N, m)`` or ``(m,)``) per group, keyed by :func:`group_key`."""
    S = np.atleast_2d(np.asarray(S, dtype=float))
    return {group_key(label, unit): float(S[:, cols].min()) for _, label, unit, cols in group_columns(kinds, units)}


def min_over_rows(rows: Iterable[Mapping], unit_of: Mapping[str, str]) -> List[Tuple[str, float, str]]:
    """``[(label, min slack, unit)]`` over ``rows`` (``{constraint name: slack}`` each, ``None``
    slacks and names without a unit skipped), in :func:`group_columns`' order (that of
    :func:`min_by_group`, so verify.json's ``min_slack_by_group`` reads the same)."""
    best: dict = {}
    for row in rows:
        for name, s in (row or {}).items():
            if s is not None and name in unit_of:
                best[name] = min(best.get(name, np.inf), float(s))
    names = list(best)
    groups = group_columns([kind_of(n) for n in names], [unit_of[n] for n in names])
    return [(label, min(best[names[j]] for j in cols), unit) for _, label, unit, cols in groups]
