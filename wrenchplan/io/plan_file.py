"""Load a stored plan once: ``solution.json`` + ``inputs/`` (+ ``verify/verify.json``).

``check-polytope``, ``report`` and ``verify`` all start from :func:`load_plan`; none of them
rebuilds the task or the model from paths of its own. The task and the robot are read from
the copies the solve wrote into ``inputs/`` (see :mod:`.plan_inputs`), so a moved or copied
results folder still loads, and an input edited since the solve is reported in
:attr:`StoredPlan.input_changes`.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Optional

from ..errors import InputError
from ..model import RobotModel
from ..state import State
from ..spec.task_spec import TaskSpec
from ..verdict import Verdict
from .plan_inputs import input_changes
from .robot_file import read_robot_spec
from .solution_file import read_solution
from .task_file import read_task

log = logging.getLogger("wrenchplan")
STATES = ("optimized", "unoptimized")
VERIFY_FOLDERS = {"optimized": "verify", "unoptimized": "verify_unoptimized"}


@dataclass(frozen=True)
class StoredPlan:
    """A results folder turned back into objects.

    Attributes:
        folder: the results folder.
        record: the parsed ``solution.json``.
        task: the task the plan was solved for (from ``inputs/task.yaml``).
        model: the robot model it was planned with (from ``inputs/robot.yaml``/``robot.urdf``).
        states: ``{"optimized": State, "unoptimized": State}`` (the second may be absent).
        verdicts: the stored verdict of each state (``solution.json``), joined with the
            verification in ``verify/verify.json`` where that exists.
        verification: ``{state name: verify.json content}`` for the verifications found.
        input_changes: text of every input that changed since the solve (empty if none).
    """

    folder: Path
    record: Mapping
    task: TaskSpec
    model: RobotModel
    states: Mapping[str, State]
    verdicts: Mapping[str, Verdict]
    verification: Mapping[str, Mapping]
    input_changes: tuple

    def state(self, name: str = "optimized") -> State:
        """One of the stored states; an :class:`InputError` names the valid ones."""
        if name not in self.states:
            raise InputError(f"no '{name}' state in this solution", self.folder / "solution.json", name,
                             choices=tuple(self.states))
        return self.states[name]

    def verdict(self, name: str = "optimized") -> Verdict:
        self.state(name)
        return self.verdicts[name]


def _state(src: Mapping, path: Path, prefix: str) -> State:
    try:
        return State(src["q"], src["tau_a"], src["f_c"], src["K_a"])
    except KeyError as exc:
        raise InputError("missing required key", path, f"{prefix}{exc.args[0]}") from None


def _read_json(path: Path) -> Optional[dict]:
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"malformed JSON: {exc}", path) from None
    return data if isinstance(data, dict) else None


def load_plan(folder: Path) -> StoredPlan:
    """Read a folder written by ``wrenchplan solve`` (or a ``solution.json`` inside one)."""
    folder = Path(folder)
    if folder.is_file():
        folder = folder.parent
    record = read_solution(folder)
    path = folder / "solution.json"
    inputs = record["inputs"]
    for key in ("task", "robot", "urdf"):
        copy = folder / str((inputs.get(key) or {}).get("copy", ""))
        if not copy.is_file():
            raise InputError(f"the plan's {key} copy {copy} is missing (solve the task again)", path, f"inputs.{key}")
    changes = input_changes(folder, inputs)
    for c in changes:
        log.warning("warning: %s", c)
    task = read_task(folder / inputs["task"]["copy"])
    model = RobotModel(read_robot_spec(folder / inputs["robot"]["copy"]))
    states = {"optimized": _state(record, path, "")}
    if isinstance(record.get("unoptimized"), Mapping):
        states["unoptimized"] = _state(record["unoptimized"], path, "unoptimized.")
    for name, st in states.items():
        if (st.q.shape, st.K_a.shape, st.f_c.shape) != ((model.nv,), (model.n_a, model.n_a), (task.contact.rows,)):
            raise InputError("state does not match the plan's robot model", path, "q" if name == "optimized" else f"{name}.q")
    verification, verdicts = {}, {}
    for name in states:
        src = record if name == "optimized" else record["unoptimized"]
        try:
            verdict = Verdict.from_dict(src["verdict"])
        except (KeyError, TypeError, ValueError):
            raise InputError("missing or malformed verdict", path, "verdict" if name == "optimized" else f"{name}.verdict") from None
        ver = _read_json(folder / VERIFY_FOLDERS[name] / "verify.json")
        if ver is not None and isinstance(ver.get("verdict"), Mapping):
            verification[name] = ver
            try:
                verdict = Verdict.from_dict(ver["verdict"])
            except (KeyError, TypeError, ValueError):
                raise InputError("malformed verdict", folder / VERIFY_FOLDERS[name] / "verify.json", "verdict") from None
        verdicts[name] = verdict
    return StoredPlan(folder, record, task, model, states, verdicts, verification, changes)


def verify_figures(folder: Path) -> dict:
    """``{verify folder: [(relative path, PNG bytes)]}``: the figures ``wrenchplan verify``
    wrote under ``verify/`` and ``verify_unoptimized/`` (the report embeds them as they are)."""
    out = {}
    for sub in VERIFY_FOLDERS.values():
        vdir = Path(folder) / sub
        if vdir.is_dir():
            out[sub] = [(p.relative_to(vdir).as_posix(), p.read_bytes()) for p in sorted(vdir.rglob("*.png"))]
    return out
