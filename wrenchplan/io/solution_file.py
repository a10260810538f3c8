"""``solution.json``: the plan written by ``solve`` and read by ``check-polytope``, ``report``
and ``verify`` (through :func:`wrenchplan.io.plan_file.load_plan`).

Format version 2: every path is relative to the folder holding ``solution.json``; the task,
the robot spec and the planned URDF are copied into ``inputs/`` with content hashes
(:mod:`.plan_inputs`); ``verdict`` is the :class:`~wrenchplan.verdict.Verdict` of each state."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable


from .._version import __version__

from ..errors import InputError
from .meshes import FORMATS, write_polytope_meshes
from .plan_inputs import relative_to, write_inputs
from .results import check_summary, dumps

FORMAT_VERSION = 2
REQUIRED = ("urdf", "joint_names", "flexible_joints", "K_f", "q", "actuated_joints", "tau_a", "tau_min",
            "tau_max", "K_a", "task_frame", "contact_frame", "task_pose", "contact", "f_e_nominal", "f_c",
            "wrench_vertices", "margins", "verdict", "inputs")


def state_record(pc) -> dict:
    """``pc``: a :class:`~wrenchplan.solve.check.PolytopeCheck`. The fields of one analysed state (the optimised one or ``unoptimized``)."""
    m, t, s = pc.model, pc.task, pc.state
    summary = check_summary(pc)
    contact = dict(t.contact.record(), point=pc.analysis.contact_point)
    return {
        "q": s.q, "tau_a": s.tau_a, "f_c": s.f_c, "K_a": s.K_a,
        "q_f": s.q[m.flex_idx],
        "contact": contact,
        "verdict": pc.verdict.to_dict(),
        "feasible": pc.verdict.accepted,
        "min_slack": summary["min_slack"],
        "binding": summary["binding"],
        "state_problems": summary["state_problems"],
        "check": summary,
    }


def plan_record(plan, final_folder: Path) -> dict:
    """Everything ``solution.json`` holds for a :class:`~wrenchplan.solve.algorithm.Plan`; paths are
    relative to ``final_folder`` (where the folder will end up). The plan must carry its
    unoptimised state (``solve_task(..., unoptimized=True)``, the default)."""
    if plan.unoptimized is None:
        raise ValueError("the plan was solved with unoptimized=False; solution.json needs the unoptimised state")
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
        "task_file": relative_to(Path(t.source), final_folder),
        "robot_file": relative_to(Path(m.spec.source), final_folder),
        "robot": m.spec.name,
        "urdf": "inputs/robot.urdf",
        "locked_joints": dict(getattr(m.spec, "locked_joints", {}) or {}),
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
        "infeasibility": None if plan.infeasibility is None else plan.infeasibility.as_dict(),
    }
    record.update(opt)
    record["unoptimized"] = unopt
    return record


def write_plan(plan, folder: Path, formats: Iterable[str] = FORMATS, final_folder: Path | None = None) -> dict:
    """Write ``solution.json``, ``inputs/`` and the meshes (``unoptimized/`` for the
    comparison state) into ``folder``; ``final_folder`` is where ``folder`` will be moved
    (default: ``folder`` itself), for the relative paths."""
    folder = Path(folder)
    final_folder = Path(final_folder) if final_folder is not None else folder
    record = plan_record(plan, final_folder)
    record["inputs"] = write_inputs(folder, final_folder, plan.task, plan.model)
    record["meshes"] = write_polytope_meshes(plan.optimized.mesh_polytopes().values(), folder, formats)
    sub = folder / "unoptimized"
    sub.mkdir()
    record["unoptimized"]["meshes"] = ["unoptimized/" + n for n in
                                        write_polytope_meshes(plan.unoptimized.mesh_polytopes().values(), sub, formats)]
    (folder / "solution.json").write_text(dumps(record), encoding="utf-8")
    return record


def write_solution_folder(plan, out_dir: Path, overwrite: bool = False, formats: Iterable[str] = FORMATS,
                          then=None) -> dict:
    """Write a results folder atomically (:func:`write_plan` into a temporary sibling of
    ``out_dir``, moved into place at the end; an existing ``out_dir`` is refused unless
    ``overwrite``); ``then(tmp, out_dir)``, when given, adds to the temporary folder before the
    move (the API's report: :func:`wrenchplan.api.write_solution`). Returns the
    ``solution.json`` record."""
    from .atomic import atomic_output_dir

    out_dir = Path(out_dir)
    with atomic_output_dir(out_dir, overwrite) as tmp:  # refuses an existing out_dir unless overwrite
        record = write_plan(plan, tmp, formats, final_folder=out_dir)
        if then is not None:
            then(tmp, out_dir)
    return record


def read_solution(folder_or_file: Path) -> dict:
    """Read and validate ``solution.json`` (a directory holding it, or the file)."""
    path = Path(folder_or_file)
    if path.is_dir():
        path = path / "solution.json"
    if not path.is_file():
        from .unreachable_file import no_plan_error, read_unreachable

        unreachable = read_unreachable(path.parent)
        if unreachable is not None:
            raise no_plan_error(path.parent, unreachable)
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
    if not isinstance(data["inputs"], dict):
        raise InputError("must be a mapping of the plan's input files", path, "inputs")
    if not isinstance(data["verdict"], dict):
        raise InputError("must be a verdict mapping", path, "verdict")
    return data
