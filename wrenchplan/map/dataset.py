"""The map as an :class:`xarray.Dataset` and its NetCDF file (``map.nc``).

Dimensions: one per varied key (coordinate = its values), plus ``joint`` (``q*``),
``actuated_joint`` (``diag K_a*``), ``contact_row`` (``f_c*``) and ``xyz`` (contact point).
``status`` is an int8 code (CF ``flag_values`` / ``flag_meanings``, and a ``legend``);
``-1`` marks a point not computed (a partial map). Attributes carry the provenance: the
task file and its text, the robot spec and its text, the wrenchplan version, the command
line and ``partial`` (1 when points are missing).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ..io.atomic import atomic_file
from ..verdict import ERROR, POINT_STATUSES

NOT_COMPUTED = -1
CODES = {name: k for k, name in enumerate(POINT_STATUSES)}  # the int8 codes of map.nc
LEGEND = ", ".join(f"{k}: {n}" for n, k in CODES.items()) + f", {NOT_COMPUTED}: not computed"
ROW_NAMES = {3: ("fx", "fy", "fz"), 6: ("fx", "fy", "fz", "mx", "my", "mz")}


def build_dataset(grid, records: Mapping[int, dict], joints: Sequence[str], actuated: Sequence[str],
                  contact_rows: int, attrs: dict):
    """Assemble the Dataset of a (possibly partial) map from the per-point records."""
    import xarray as xr

    shape = grid.shape
    dims = tuple(a.key for a in grid.axes)
    n = grid.size

    def full(value, dtype, *extra):
        return np.full((n,) + extra, value, dtype=dtype)

    status = full(NOT_COMPUTED, np.int8)
    slack, t_solve, t_wall = full(np.nan, float), full(np.nan, float), full(np.nan, float)
    by_kind = {"torque": full(np.nan, float), "contact": full(np.nan, float)}
    vertex = full(-1, np.int32)
    strings = {k: full("", object) for k in ("binding_constraint", "binding_kind", "slack_unit", "warm", "message")}
    vec = {"q": full(np.nan, float, len(joints)), "K_a": full(np.nan, float, len(actuated)),
           "f_c": full(np.nan, float, contact_rows), "contact_point": full(np.nan, float, 3)}
    rec_keys = {"q": "q", "K_a": "K_a_diag", "f_c": "f_c", "contact_point": "contact_point"}
    for i, rec in records.items():
        status[i] = CODES.get(rec.get("status"), CODES[ERROR])
        if rec.get("min_slack") is not None:
            slack[i] = rec["min_slack"]
        for kind, arr in by_kind.items():
            v = (rec.get("min_slack_by_kind") or {}).get(kind)
            arr[i] = np.nan if v is None else v
        t_solve[i] = rec.get("solve_time", np.nan) if rec.get("solve_time") is not None else np.nan
        t_wall[i] = rec.get("wall_time", np.nan) if rec.get("wall_time") is not None else np.nan
        vertex[i] = rec.get("binding_vertex", -1)
        for k, arr in strings.items():
            arr[i] = str(rec.get(k) or "")
        for k, arr in vec.items():
            val = rec.get(rec_keys[k])
            if val is not None and len(val) == arr.shape[1]:
                arr[i] = val

    units = sorted({u for u in strings["slack_unit"] if u})
    data_vars = {
        "status": (dims, status.reshape(shape), {
            "long_name": "status of the grid point", "legend": LEGEND,
            "flag_values": np.array(list(CODES.values()) + [NOT_COMPUTED], dtype=np.int8),
            "flag_meanings": " ".join(list(CODES) + ["not_computed"])}),
        "min_slack": (dims, slack.reshape(shape), {
            "long_name": "smallest vertex slack of W_e^d in W_e (3.22, 3.25, 3.26); >= 0 feasible",
            "units": units[0] if len(units) == 1 else " or ".join(units) + " (see slack_unit)"}),
        "slack_unit": (dims, strings["slack_unit"].reshape(shape), {"long_name": "unit of min_slack at the point"}),
        "min_slack_torque": (dims, by_kind["torque"].reshape(shape), {"long_name": "smallest torque slack", "units": "N m (N for prismatic joints)"}),
        "min_slack_contact": (dims, by_kind["contact"].reshape(shape), {"long_name": "smallest contact slack", "units": "N"}),
        "binding_constraint": (dims, strings["binding_constraint"].reshape(shape), {"long_name": "binding constraint (smallest slack)"}),
        "binding_kind": (dims, strings["binding_kind"].reshape(shape), {"long_name": "kind of the binding constraint (torque / contact)"}),
        "binding_vertex": (dims, vertex.reshape(shape), {"long_name": "vertex of W_e^d with the smallest slack (-1: none)"}),
        "solve_time": (dims, t_solve.reshape(shape), {"long_name": "solve time of the kept plan", "units": "s"}),
        "wall_time": (dims, t_wall.reshape(shape), {"long_name": "wall time of the point in its worker", "units": "s"}),
        "warm": (dims, strings["warm"].reshape(shape), {"long_name": "start of the kept plan: warm / cold / cold-fallback"}),
        "message": (dims, strings["message"].reshape(shape), {"long_name": "error or unreachable message"}),
        "q": (dims + ("joint",), vec["q"].reshape(shape + (len(joints),)), {"long_name": "nominal configuration q* (3.33)", "units": "rad or m"}),
        "K_a": (dims + ("actuated_joint",), vec["K_a"].reshape(shape + (len(actuated),)), {"long_name": "diagonal of the active stiffness K_a* (3.34)", "units": "N m/rad or N/m"}),
        "f_c": (dims + ("contact_row",), vec["f_c"].reshape(shape + (contact_rows,)), {"long_name": "nominal contact wrench f_c* (applied by the robot)", "units": "N (N m)"}),
        "contact_point": (dims + ("xyz",), vec["contact_point"].reshape(shape + (3,)), {"long_name": "support contact point", "units": "m"}),
    }
    coords = {a.key: (a.key, np.asarray(a.values, dtype=float)) for a in grid.axes}
    coords.update(joint=list(joints), actuated_joint=list(actuated), contact_row=list(ROW_NAMES[contact_rows]),
                  xyz=["x", "y", "z"])
    done = len(records)
    full_attrs = dict(attrs)
    full_attrs.update(points_done=done, points_total=n, partial=int(done < n))
    return xr.Dataset(data_vars, coords=coords, attrs=full_attrs)


def write_netcdf(ds, path: Path) -> None:
    """Write ``ds`` to ``path`` through a temporary sibling and ``os.replace``."""
    with atomic_file(Path(path), suffix=".nc") as tmp:
        ds.to_netcdf(tmp, engine="netcdf4")


def open_map(path: Path):
    """Load a ``map.nc`` (fully, the file is closed on return)."""
    import xarray as xr

    with xr.open_dataset(Path(path), engine="netcdf4") as ds:
        return ds.load()
