"""``wrenchplan report DIR``: the HTML/Markdown report of a solution directory."""

from __future__ import annotations

from pathlib import Path

import click

from ..report.build import build_report
from .options import library_errors, out_option, overwrite_option


@click.command("report")
@click.argument("directory", type=click.Path(file_okay=False))
@out_option
@overwrite_option
@library_errors
def report(directory, out, overwrite):
    """Build report.html, report.md, figures/ and scene.glb for the solution in DIRECTORY.

    Written into DIRECTORY (or --out), atomically; an existing report is replaced only with
    --overwrite. Exit code 0: written, 2: bad input (nothing written).
    """
    files = build_report(Path(directory), None if out is None else Path(out), overwrite)
    html = next(f for f in files if f.name == "report.html")
    click.echo(str(html))
