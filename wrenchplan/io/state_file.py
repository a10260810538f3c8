"""Read a state file: a hand-written YAML/JSON state or a ``solution.json`` written by solve."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..model import RobotModel
from ..state import State
from .schema import Section, load_mapping

STATE_KEYS = ("q", "tau_a", "f_c", "K_a", "joint_names")


def _vector_by_name(sec: Section, key: str, names, default=...):
    """A vector given as a list in ``names`` order or as a ``{name: value}`` mapping."""
    raw = sec.raw(key, default)
    if isinstance(raw, dict):
        sub = sec.section(key)
        sub.allow(names)
        missing = [n for n in names if n not in raw]
        if missing:
            raise sec.error(key, f"missing values for {missing}")
        return np.array([sub.number(n) for n in names])
    return sec.array(key, (len(names),), default)


def read_state(path: Path, model: RobotModel, contact_rows: int) -> State:
    """Parse a state; a ``solution.json`` is read from its ``q``/``tau_a``/``f_c``/``K_a``."""
    path = Path(path)
    data = load_mapping(path)
    sec = Section(data, path)
    if "wrenchplan_version" in data:  # a solution file: take the optimised state
        sec = Section({k: data[k] for k in STATE_KEYS if k in data}, path)
    sec.allow(STATE_KEYS)
    if sec.has("joint_names"):
        names = sec.strings("joint_names")
        if tuple(names) != model.joint_names:
            raise sec.error("joint_names", f"do not match the robot's joints {list(model.joint_names)}")
    q = _vector_by_name(sec, "q", model.joint_names)
    tau_a = _vector_by_name(sec, "tau_a", model.spec.actuated_joints)
    f_c = sec.array("f_c", (contact_rows,))
    K = sec.array("K_a")
    n_a = model.n_a
    if K.shape == (n_a,):
        K = np.diag(K)
    elif K.shape != (n_a, n_a):
        raise sec.error("K_a", f"must be {n_a} diagonal values or a {n_a}x{n_a} matrix, got shape {K.shape}")
    return State(q, tau_a, f_c, K)
