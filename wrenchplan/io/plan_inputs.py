"""The inputs a plan was made from, kept in its results folder (``inputs/``).

A results folder must stay usable when it is moved or copied (to a colleague, into CI
artifacts): ``solve`` writes into ``inputs/``

* ``task.yaml`` — the task file as parsed, with ``robot: robot.yaml``;
* ``robot.yaml`` — the robot spec as planned (``urdf: robot.urdf``);
* ``robot.urdf`` — the URDF of the model actually planned with;

and ``solution.json["inputs"]`` records, for each, the path of the original relative to
the folder and the SHA-256 of its content. :func:`input_changes` compares the originals,
where they can still be found, with those hashes: an edited task file is reported as a
changed input, while the plan is still analysed with the copy it was made from.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Optional

import numpy as np
import yaml

from ..errors import InputError
from .robot_file import example_robot_data_share
from .schema import load_mapping

INPUTS_DIR = "inputs"
ERD_TOKEN = "example-robot-data"


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path) -> str:
    return sha256_bytes(Path(path).read_bytes())


def relative_to(path: Path, folder: Path) -> str:
    """``path`` relative to ``folder`` (with ``..`` where needed), POSIX separators."""
    return Path(os.path.relpath(Path(path).resolve(), Path(folder).resolve())).as_posix()


def _package_dir_entry(path: Path) -> str:
    """The installed example-robot-data share folder is stored by name, anything else as a path."""
    try:
        share = example_robot_data_share().resolve()
    except InputError:
        share = None
    p = Path(path).resolve()
    if share is not None and (p == share or share in p.parents):
        return ERD_TOKEN
    return str(p)


def _spec_mapping(spec, urdf_name: str) -> dict:
    """A robot spec mapping equivalent to ``spec`` with its URDF at ``urdf_name``."""
    dirs = []
    for d in spec.package_dirs:
        entry = _package_dir_entry(d)
        if entry not in dirs:
            dirs.append(entry)
    return {
        "name": spec.name,
        "urdf": urdf_name,
        "package_dirs": dirs,
        "flexible_joints": list(spec.flexible_joints),
        "K_f": np.asarray(spec.K_f).tolist(),
        "B_f": np.asarray(spec.B_f).tolist(),
        "actuated_joints": list(spec.actuated_joints),
        "support_frame": spec.support_frame,
        "task_frame": spec.task_frame,
        "torque_limits": {k: [float(v[0]), float(v[1])] for k, v in dict(spec.torque_limits).items()},
        "position_limits": {k: [float(v[0]), float(v[1])] for k, v in dict(spec.position_limits).items()},
        "K_a_bounds": {"min_per_tau_lim": float(spec.K_a_min_per_tau_lim),
                       "max_per_tau_lim": float(spec.K_a_max_per_tau_lim)},
        "collision": _collision_mapping(spec),
    }


def _collision_mapping(spec) -> dict:
    """The spec's disabled pairs; ``auto_pairs: false`` when it declares none and gets no automatic
    set-up (opted out, or an SRDF without pairs), so the copy is planned with the same pairs."""
    out = {"disabled_pairs": [list(p) for p in getattr(spec, "disabled_pairs", ())]}
    if not out["disabled_pairs"] and not getattr(spec, "uses_auto_pairs", False):
        out["auto_pairs"] = False
    return out


def planned_urdf_text(model) -> str:
    """The URDF of the model planned with: the composed text when the model has one."""
    text = getattr(model, "urdf_text", None)
    if text:
        return text
    return Path(model.spec.urdf).read_text(encoding="utf-8")


def write_inputs(folder: Path, final_folder: Path, task, model) -> dict:
    """Write ``inputs/`` into ``folder`` (the temporary output) and return the
    ``solution.json["inputs"]`` record, with originals relative to ``final_folder``. The task
    copy is the mapping the task was parsed from (``task.mapping``: a map point's varied
    values included), not a re-read of its file."""
    sub = Path(folder) / INPUTS_DIR
    sub.mkdir(exist_ok=True)
    task_path = Path(task.source)
    data = dict(task.mapping) if task.mapping is not None else load_mapping(task_path)
    data["robot"] = "robot.yaml"
    task_text = ("# copy of the task file this plan was solved from (robot: the planned robot spec)\n"
                 + yaml.safe_dump(data, sort_keys=False))
    locked = dict(getattr(model.spec, "locked_joints", {}) or {})
    note = "".join(f"#   {k}: {float(v):g}\n" for k, v in locked.items())
    spec_text = ("# the robot spec this plan was solved with (urdf: the planned model)\n"
                 + ("# joints locked in robot.urdf (fixed joints at these values [rad | m]):\n" + note if locked else "")
                 + yaml.safe_dump(_spec_mapping(model.spec, "robot.urdf"), sort_keys=False))
    urdf_text = planned_urdf_text(model)
    (sub / "task.yaml").write_text(task_text, encoding="utf-8")
    (sub / "robot.yaml").write_text(spec_text, encoding="utf-8")
    (sub / "robot.urdf").write_text(urdf_text, encoding="utf-8")

    def entry(copy: str, original: Optional[Path], original_sha: Optional[str], text: str) -> dict:
        return {"copy": f"{INPUTS_DIR}/{copy}",
                "original": None if original is None else relative_to(original, final_folder),
                "sha256": original_sha, "copy_sha256": sha256_bytes(text.encode("utf-8"))}

    task_sha = sha256_file(task_path) if task_path.is_file() else sha256_bytes(task_text.encode())
    spec_path = Path(model.spec.source)
    spec_sha = sha256_file(spec_path) if spec_path.is_file() else None
    return {
        "task": entry("task.yaml", task_path if task_path.is_file() else None, task_sha, task_text),
        "robot": entry("robot.yaml", spec_path if spec_path.is_file() else None, spec_sha, spec_text),
        "urdf": _urdf_entry(entry, model, urdf_text),
    }


def _urdf_entry(entry, model, urdf_text: str) -> dict:
    """The URDF's record: its file is the original when the model was built from it as it
    is; a composed model (base, locked joints) has no original to compare with."""
    path = Path(model.spec.urdf)
    if path.is_file() and path.read_text(encoding="utf-8") == urdf_text:
        return entry("robot.urdf", path, sha256_file(path), urdf_text)
    return entry("robot.urdf", None, None, urdf_text)


LABELS = {"task": "task file", "robot": "robot spec", "urdf": "URDF"}


def input_changes(folder: Path, inputs: dict) -> tuple:
    """Text of every input that differs from what the plan was made with.

    The copies in ``inputs/`` are checked against their recorded hashes (an edited copy is
    a change); the originals, where they are still found relative to the folder, against
    theirs. An original that is no longer there is not a change (a moved folder).
    """
    folder = Path(folder)
    out = []
    for key, label in LABELS.items():
        rec = inputs.get(key) or {}
        copy = folder / rec.get("copy", "")
        if not copy.is_file():
            out.append(f"{label} copy {rec.get('copy')} is missing")
        elif rec.get("copy_sha256") and sha256_file(copy) != rec["copy_sha256"]:
            out.append(f"{label} copy {rec.get('copy')} was edited after the solve")
        original = rec.get("original")
        if original and rec.get("sha256"):
            path = folder / original
            if path.is_file() and sha256_file(path) != rec["sha256"]:
                out.append(f"{label} {path} changed since the solve (the plan was made with {rec['copy']})")
    return tuple(out)
