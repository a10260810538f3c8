"""The report section of a map folder (``wrenchplan map --out DIR``): counts per status,
the margin range, the binding constraints, the heat map, and where the feasible region
ends. Reads ``DIR/map.nc`` only."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import List

import numpy as np

from ..errors import InputError
from . import Block, Bullets, Heading, Paragraph, Table, to_figure


def is_map_folder(folder: Path) -> bool:
    return (Path(folder) / "map.nc").is_file()


def _axes_text(ds) -> List[str]:
    out = []
    for d in ds["status"].dims:
        v = np.asarray(ds[d].values, dtype=float)
        step = f", step {v[1] - v[0]:g}" if v.size > 1 else ""
        out.append(f"`{d}`: {v[0]:g} to {v[-1]:g} ({v.size} values{step})")
    return out


def map_blocks(folder: Path) -> List[Block]:
    """Blocks of the map section for the map folder ``folder``."""
    from ..map.dataset import CODES, NOT_COMPUTED, open_map
    from ..map.figures import figure_map_1d, figure_map_2d

    path = Path(folder) / "map.nc"
    ds = open_map(path)
    names = {k: n for n, k in CODES.items()}
    names[NOT_COMPUTED] = "not computed"
    missing = [v for v in ("status", "min_slack", "binding_constraint", "solve_time") if v not in ds]
    if missing:
        raise InputError(f"not a map written by wrenchplan map (no variable {', '.join(missing)})", path)
    status = np.asarray(ds["status"].values).ravel()
    unknown = sorted({int(s) for s in status} - set(names))
    if unknown:
        raise InputError(f"not a map written by wrenchplan map (status codes {unknown})", path)
    counts = Counter(names[int(s)] for s in status)
    slack = np.asarray(ds["min_slack"].values, dtype=float)
    finite = slack[np.isfinite(slack)]
    feasible = status == CODES["feasible"]
    binding = Counter(str(b) for b in np.asarray(ds["binding_constraint"].values).ravel() if str(b))
    rows = [["points", f"{ds.attrs.get('points_done')} of {ds.attrs.get('points_total')}"
                       + (" (PARTIAL map)" if int(ds.attrs.get("partial", 0)) else "")]]
    rows += [[name, str(counts.get(name, 0))] for name in list(CODES) + ["not computed"]]
    if finite.size:
        rows.append(["min slack range", f"{finite.min():.3f} to {finite.max():.3f} {ds['min_slack'].attrs.get('units', '')}"])
    times = np.asarray(ds["solve_time"].values, dtype=float)
    if np.isfinite(times).any():
        rows.append(["solve time per point", f"median {np.nanmedian(times):.2f} s, max {np.nanmax(times):.2f} s"])
    blocks: List[Block] = [
        Heading("Feasibility map"),
        Paragraph(f"Task `{ds.attrs.get('task_file', '')}` solved at every point of the grid "
                  f"(wrenchplan {ds.attrs.get('wrenchplan_version', '')}; command `{ds.attrs.get('command', '')}`)."),
        Bullets(_axes_text(ds)),
        Table("map_counts", ["item", "value"], rows, "Points per status (map.nc)."),
    ]
    if binding:
        bind = np.asarray(ds["binding_constraint"].values).ravel()
        brows = [[name, str(n), str(int(np.sum(feasible & (bind == name))))] for name, n in binding.most_common()]
        blocks.append(Table("map_binding", ["binding constraint", "points", "of which feasible"], brows,
                            "The constraint with the smallest slack, per point."))
    infeasible = (status == CODES["infeasible"]) & np.isfinite(slack.ravel())
    if feasible.any() and infeasible.any():
        bind = np.asarray(ds["binding_constraint"].values).ravel()
        ends = Counter(str(b) for b in bind[infeasible]).most_common(1)[0][0]
        blocks.append(Paragraph(f"{int(feasible.sum())} of {status.size} points are feasible; where the map is "
                                f"infeasible the binding constraint is most often `{ends}`."))
    fig = figure_map_1d(ds) if ds["status"].ndim == 1 else figure_map_2d(ds)
    blocks.append(to_figure("map", fig, "Margin (min slack) with the feasible boundary (min slack = 0) and the "
                                        "binding constraint per grid point."))
    return blocks
