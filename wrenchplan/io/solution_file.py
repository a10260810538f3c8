"""``solution.json``: the plan written by ``solve`` and read by ``check-polytope``, ``report``
and ``verify``. Format version 1; the fields named in the solve issue keep their names."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np

from .. import __version__
from ..check import PolytopeCheck
from ..errors import InputError
from .meshes import FORMATS, write_polytope_meshes
from .results import check_summary, dumps

FORMAT_VERSION = 1
REQUIRED = ("urdf", "joint_names", "flexible_joints", "K_f", "q", "actuated_joints", "tau_a", "tau_min",
            "tau_max", "K_a", "task_frame", "contact_frame", "task_pose", "contact", "f_e_nominal", "f_c",
            "wrench_vertices", "margins", "feasible", "min_slack")


def state_record(pc: PolytopeCheck) -> dict:
    """The fields of one analysed state (the optimised one or ``unoptimized``)."""
    m, t, s = pc.model, pc.task, pc.state
    summary = check_summary(pc)
    contact = {"type": t.contact.type, "rows": t.contact.rows, "point": pc.analysis.contact_point,
               "normal": t.contact.normal}
    if t.contact.type == "bilateral":
        contact["alpha"] = t.contact.alpha
        if t.contact.rows == 6:
            contact["alpha_moment"] = t.contact.alpha_moment
    else:
        contact["mu"] = t.contact.mu
    return {
        "q": s.q, "tau_a": s.tau_a, "f_c": s.f_c, "K_a": s.K_a,
        "q_f": s.q[m.flex_idx],
        "contact": contact,
        "feasible": summary["feasible"],
        "min_slack": summary["min_slack"],
        "binding": summary["binding"],
        "state_problems": summary["state_problems"],
        "check": summary,
    }


def plan_record(plan) -> dict:
    """Everything ``solution.json`` holds for a :class:`~wrenchplan.solve.Plan`."""
    m, t = plan.model, plan.task
    opt = state_record(plan.optimized)
    unopt = state_record(plan.unoptimized)
    K_min, K_max = m.K_a_bounds
    pose = {"position": t.position, "orientation": t.orientation}
    record = {
        "format_version": FORMAT_VERSION,
        "wrenchplan_version": __version__,
        "seed": t.solver.seed,
        "task_name": t.name,
        "task_file": str(Path(t.source).resolve()),
        "robot_file": str(Path(m.spec.source).resolve()),
        "robot": m.spec.name,
        "urdf": str(m.spec.urdf),
        "package_dirs": [str(p) for p in m.spec.package_dirs],
        "joint_names": list(m.joint_names),
        "flexible_joints": list(m.spec.flexible_joints),
        "K_f": m.spec.K_f, "B_f": m.spec.B_f,
        "actuated_joints": list(m.spec.actuated_joints),
        "tau_min": m.tau_min, "tau_max": m.tau_max,
        "q_lower": m.q_lower, "q_upper": m.q_upper,
        "K_a_bounds": {"min": K_min, "max": K_max},
        "task_frame": m.spec.task_frame, "contact_frame": m.spec.support_frame,
        "task_rows": t.task_rows,
        "task_pose": pose,
        "f_e_nominal": t.wrench_set.nominal,
        "wrench_vertices": t.wrench_set.vertices,
        "wrench_set_kind": t.wrench_set.kind,
        "margins": vars(t.margins),
        "timings": plan.timings,
        "evaluations": plan.evaluations,
        "ik": {"success": plan.ik.success, "errors": plan.ik.errors, "steps": plan.ik.iterations, "q": plan.ik.q},
        "config_optimization": {"status": plan.config.cobyla.status, "cost": plan.config.cost,
                                "equality_residual": plan.config.equality_residual,
                                "inequality_violation": plan.config.inequality_violation},
        "stiffness_optimization": {"status": plan.stiffness.cobyla.status, "max_violation": plan.stiffness.max_violation},
        "rounds": list(plan.rounds),
    }
    record.update(opt)
    record["verdict"] = "feasible" if opt["feasible"] else "infeasible"
    record["unoptimized"] = unopt
    return record


def write_plan(plan, folder: Path, formats: Iterable[str] = FORMATS) -> dict:
    """Write ``solution.json`` and the meshes (``unoptimized/`` for the comparison state)."""
    folder = Path(folder)
    record = plan_record(plan)
    record["meshes"] = write_polytope_meshes(plan.optimized.mesh_polytopes().values(), folder, formats)
    sub = folder / "unoptimized"
    sub.mkdir()
    record["unoptimized"]["meshes"] = ["unoptimized/" + n for n in
                                        write_polytope_meshes(plan.unoptimized.mesh_polytopes().values(), sub, formats)]
    (folder / "solution.json").write_text(dumps(record), encoding="utf-8")
    return record


def read_solution(folder_or_file: Path) -> dict:
    """Read and validate ``solution.json`` (a directory holding it, or the file)."""
    path = Path(folder_or_file)
    if path.is_dir():
        path = path / "solution.json"
    if not path.is_file():
        raise InputError("no solution.json here (run `wrenchplan solve` first)", path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"malformed JSON: {exc}", path) from None
    if not isinstance(data, dict):
        raise InputError("top level must be an object", path)
    version = data.get("format_version")
    if version != FORMAT_VERSION:
        raise InputError(f"solution format {version!r} is not supported (this wrenchplan reads {FORMAT_VERSION}; "
                         "solve the task again)", path, "format_version")
    for key in REQUIRED:
        if key not in data:
            raise InputError("missing required key", path, key)
    if not Path(data["urdf"]).is_file():
        raise InputError(f"URDF not found: {data['urdf']}", path, "urdf")
    return data


def as_array(data: dict, key: str) -> np.ndarray:
    return np.array(data[key], dtype=float)
