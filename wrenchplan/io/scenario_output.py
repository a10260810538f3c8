"""Outputs of ``wrenchplan simulate``: ``timeseries.nc``, the PNG figures and ``summary.json``.

Written into the temporary folder of :func:`~wrenchplan.io.atomic.atomic_output_dir` (the
caller moves it into place, with the ownership marker); the dataset and the summary are
:func:`wrenchplan.mast.report.scenario_dataset` / ``scenario_summary``, the figures
:func:`wrenchplan.mast.figures.scenario_figures` (matplotlib figures, saved here by their
``savefig``; io imports none of them).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping


def summary_text(summary: dict) -> str:
    """``summary.json`` as written and as ``simulate --json`` prints it (2-space indent)."""
    return json.dumps(summary, indent=2)


def write_scenario_output(folder: Path, dataset, figures: Mapping[str, object], summary: dict) -> None:
    """``folder/timeseries.nc``, ``folder/<stem>.png`` per figure (110 dpi, tight box) and
    ``folder/summary.json``."""
    folder = Path(folder)
    dataset.to_netcdf(folder / "timeseries.nc")
    for stem, fig in figures.items():
        fig.savefig(folder / f"{stem}.png", dpi=110, bbox_inches="tight")
    (folder / "summary.json").write_text(summary_text(summary) + "\n", encoding="utf-8")
