"""Outputs of ``wrenchplan check-polytope --out DIR``: ``check.json`` and the polytope meshes.

Written into the temporary folder of :func:`~wrenchplan.io.atomic.atomic_output_dir` (the
caller moves it into place, with the ownership marker). The check result is duck-typed (a
:class:`wrenchplan.solve.check.PolytopeCheck`: ``mesh_polytopes()``); io does not import it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

from .meshes import write_polytope_meshes
from .results import dumps


def write_check_output(folder: Path, result, summary: dict, formats: Iterable[str]) -> None:
    """The meshes of ``result``'s polytopes in ``formats`` (their names recorded in
    ``summary["meshes"]``), then ``folder/check.json`` (``summary``)."""
    folder = Path(folder)
    summary["meshes"] = write_polytope_meshes(result.mesh_polytopes().values(), folder, formats)
    (folder / "check.json").write_text(dumps(summary), encoding="utf-8")
