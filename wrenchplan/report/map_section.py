"""The report section of a map folder (``wrenchplan map --out DIR``): counts per status,
the margin range, the binding constraints, the heat map, and where the feasible region
ends. Reads ``DIR/map.nc`` only."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import List, Optional, Tuple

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


def best_kept_plan(folder: Path) -> Optional[Tuple[Path, str]]:
    """The kept plan (``DIR/plans/<i>/``, ``map --keep-plans``) of the largest min slack among
    the feasible points (else among all kept points with a finite slack, else the lowest
    index) and a few words saying which (``plans/<i>/ (x = ..., min slack ...)``); ``None``
    when the map keeps no plan."""
    from ..map.dataset import CODES, open_map

    plans = Path(folder) / "plans"
    kept = sorted(int(p.name) for p in plans.glob("*") if p.name.isdigit() and (p / "solution.json").is_file()) \
        if plans.is_dir() else []
    if not kept:
        return None
    ds = open_map(Path(folder) / "map.nc")
    slack = np.asarray(ds["min_slack"].values, dtype=float).ravel()
    status = np.asarray(ds["status"].values).ravel()
    kept = [i for i in kept if i < slack.size] or kept[:1]
    scored = [i for i in kept if i < slack.size and np.isfinite(slack[i])]
    feasible = [i for i in scored if status[i] == CODES["feasible"]]
    pool = feasible or scored
    best = max(pool, key=lambda i: (slack[i], -i)) if pool else kept[0]
    where = ", ".join(f"{d} = {float(ds[d].values[k]):g}"
                      for d, k in zip(ds["status"].dims, np.unravel_index(best, ds["status"].shape))) \
        if best < slack.size else ""
    why = ("the largest min slack of the feasible points" if feasible else
           "the largest min slack of the kept points (none feasible)" if scored else "the first kept plan")
    margin = f", min slack {slack[best]:.3f}" if best < slack.size and np.isfinite(slack[best]) else ""
    return plans / str(best), f"`plans/{best}/` ({where}{margin}: {why})"


def covers(values: np.ndarray, status: np.ndarray, names: dict, what: str) -> str:
    """What a statistic of ``values`` (one per point, NaN where the point has none) covers:
    `` over the N solved points; M unreachable points have no solve time``."""
    has = np.isfinite(values)
    missing = Counter(names[int(s)] for s in status[~has])
    text = f" over the {int(has.sum())} solved point{'s' if has.sum() != 1 else ''}"
    if missing:
        parts = [f"{n} {name}" for name, n in sorted(missing.items(), key=lambda kv: (-kv[1], kv[0]))]
        total = sum(missing.values())
        text += f"; {', '.join(parts)} point{'s' if total != 1 else ''} {'have' if total != 1 else 'has'} no {what}"
    return text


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
        rows.append(["min slack range", f"{finite.min():.3f} to {finite.max():.3f} {ds['min_slack'].attrs.get('units', '')}"
                     + covers(slack.ravel(), status, names, "min slack")])
    times = np.asarray(ds["solve_time"].values, dtype=float).ravel()
    if np.isfinite(times).any():
        rows.append(["solve time per point", f"median {np.nanmedian(times):.2f} s, max {np.nanmax(times):.2f} s"
                     + covers(times, status, names, "solve time")])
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
