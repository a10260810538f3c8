"""``unreachable.json``: the results folder of a task whose targets the IK could not reach.

``wrenchplan solve`` writes it instead of ``solution.json`` (exit 1, a negative verdict like
``infeasible``): the best IK configuration, every target's error, the
:class:`~wrenchplan.solve.diagnosis.Diagnosis` (its causes, each naming the file and key at fault),
and ``inputs/`` (the task, robot spec and URDF copies, as a plan folder has them), so that
``wrenchplan report DIR`` can draw the robot where it got stuck."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

from .._version import __version__
from ..errors import InputError
from .plan_inputs import relative_to, write_inputs
from .results import dumps

FILE = "unreachable.json"
FORMAT = "wrenchplan-unreachable/1"
STATUS = "unreachable"


def unreachable_record(task, model, diagnosis, final_folder: Path) -> dict:
    """What ``unreachable.json`` holds (paths relative to ``final_folder``)."""
    return {
        "format": FORMAT, "wrenchplan_version": __version__, "status": STATUS,
        "verdict": {"status": STATUS, "accepted": False, "reasons": [c.message for c in diagnosis.causes]},
        "feasible": False, "message": diagnosis.headline(),
        "task_name": task.name, "robot": model.spec.name,
        "task_file": relative_to(Path(task.source), final_folder),
        "robot_file": relative_to(Path(model.spec.source), final_folder),
        "joint_names": list(model.joint_names),
        "task_frame": model.spec.task_frame, "contact_frame": model.spec.support_frame,
        "task_position": task.position, "contact_point": task.contact_point,
        "clearance": float(task.margins.clearance),
        "diagnosis": diagnosis.to_dict(),
    }


def write_unreachable(task, model, diagnosis, folder: Path, final_folder: Optional[Path] = None) -> dict:
    """Write ``unreachable.json`` and ``inputs/`` into ``folder`` (to be moved to ``final_folder``)."""
    folder = Path(folder)
    final_folder = Path(final_folder) if final_folder is not None else folder
    record = unreachable_record(task, model, diagnosis, final_folder)
    record["inputs"] = write_inputs(folder, final_folder, task, model)
    (folder / FILE).write_text(dumps(record), encoding="utf-8")
    return record


def read_unreachable(folder: Path) -> Optional[dict]:
    """The record of an unreachable-results folder, or ``None`` when ``folder`` is not one."""
    path = Path(folder) / FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError("unreadable or malformed JSON", path) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"not an unreachable record of this wrenchplan (format {FORMAT})", path, "format")
    for key in ("diagnosis", "inputs", "message"):
        if key not in data:
            raise InputError("missing required key", path, key)
    return data


def no_plan_error(folder: Path, record: dict) -> InputError:
    """What ``check-polytope``/``verify`` say about a folder that holds no plan."""
    return InputError(f"no plan here: the task is unreachable ({record['message']})", Path(folder) / FILE)
