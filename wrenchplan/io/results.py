"""Machine-readable summaries (JSON-ready dicts) of analyses and checks."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np


def jsonable(value: Any) -> Any:
    """Arrays to lists, NaN/inf to ``None``, mappings to dicts, recursively."""
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, Mapping):  # a dict, or a verdict record (wrenchplan.verdict) read as its mapping
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    return value


def dumps(value: Any) -> str:
    return json.dumps(jsonable(value), indent=2, sort_keys=False) + "\n"


def polytope_summary(pc) -> dict:
    """``pc``: a :class:`~wrenchplan.solve.check.PolytopeCheck`. Volumes, extents and boundedness of each set; coverage of ``W_e^d``."""
    p = pc.polytopes
    out = {}
    for key, poly in (("W_e_d", p.desired), ("W_e_tau", p.torque), ("W_e_c", p.contact), ("W_e", p.feasible)):
        if poly is None:
            continue
        ext = poly.extent()
        out[key] = {
            "volume": poly.volume,
            "n_vertices": int(len(poly.vertices)),
            "min": ext[0], "max": ext[1],
            "clipped": p.touches_clip(poly) if key != "W_e_d" else False,
        }
    return {
        "sets": out,
        "coverage_of_W_e_d": p.coverage(),
        "clip_box": {"min": p.clip_lower, "max": p.clip_upper},
        "volume_unit": "N^3" if pc.task.task_rows == 3 else "N^3 (N m)^3",
        "friction_cone_in_volumes": pc.task.contact.mesh_note() if p.contact is not None else None,
        "contact_set_exact_in_meshes": pc.task.contact.polytope_is_exact,
    }


def check_summary(pc) -> dict:
    """``pc``: a :class:`~wrenchplan.solve.check.PolytopeCheck`. Everything ``check.json`` holds."""
    a, c, verdict = pc.analysis, pc.analysis.check, pc.verdict
    table = []
    for i, v in enumerate(c.vertices):
        row = {"vertex": i, "f_e": v, "tau_a": c.tau_a[i], "slacks": dict(zip(c.names, c.slacks[i]))}
        if c.f_c is not None:
            row["f_c"] = c.f_c[i]
        row["min_slack"] = float(c.slacks[i].min())
        table.append(row)
    return {
        "task": pc.task.name,
        "robot": pc.model.spec.name,
        "with_contact": a.with_contact,
        "contact": {"type": pc.task.contact.type, "rows": pc.task.contact.rows},
        "verdict": verdict.to_dict(),
        "feasible": verdict.accepted,
        "wrench_set_fits": verdict.wrench_set_fits,
        "state_problems": list(verdict.state_problems),
        "min_slack": c.min_slack,
        "min_slack_by_kind": c.min_slack_by_kind(),
        "binding": c.binding,
        "violations": c.violations(),
        "margins": vars(pc.task.margins),
        "state_checks": {
            "equilibrium_residual_max": float(np.abs(a.equilibrium_residual).max()),
            "task_position_error": float(np.linalg.norm(a.task_position_error)),
            "task_orientation_error": None if a.task_orientation_error is None else float(np.linalg.norm(a.task_orientation_error)),
            "contact_surface_error": a.contact_error,
            "contact_point": a.contact_point,
            "limit_violations": list(a.limit_violations),
            "Kbar_min_eig": a.Kbar_min_eig,
            "K_e_min_eig": a.K_e_min_eig,
        },
        "K_e": a.maps.K_e,
        "constraints": {"names": c.names, "units": c.units},
        "vertices": table,
        "polytopes": polytope_summary(pc),
    }
