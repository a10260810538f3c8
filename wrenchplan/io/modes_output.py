"""Outputs of ``wrenchplan modes``: ``modes.nc``, the PNG figures and ``summary.json``.

Written into the temporary folder of :func:`~wrenchplan.io.atomic.atomic_output_dir` (the
caller moves it into place, with the ownership marker); the dataset is built by
:func:`wrenchplan.mast.modes_run.modes_dataset`, the figures are PNG bytes drawn by
:mod:`wrenchplan.report.figures_modes` (io imports neither).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

from .results import dumps


def write_modes_output(folder: Path, dataset, figures: Mapping[str, bytes], summary: dict) -> None:
    """``folder/modes.nc`` (``dataset.to_netcdf``), ``folder/<name>`` for each figure and
    ``folder/summary.json`` (:func:`~wrenchplan.io.results.dumps` of ``summary``)."""
    folder = Path(folder)
    dataset.to_netcdf(folder / "modes.nc")
    for name, png in figures.items():
        (folder / name).write_bytes(png)
    (folder / "summary.json").write_text(dumps(summary), encoding="utf-8")
