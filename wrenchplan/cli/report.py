"""``wrenchplan report DIR``: the HTML/Markdown report of a results folder."""

from __future__ import annotations

from pathlib import Path

import click

from .options import library_errors, out_option, overwrite_option, verbosity_options


@click.command("report")
@click.argument("directory", type=click.Path(file_okay=False))
@out_option
@overwrite_option
@verbosity_options
@library_errors
def report(directory, out, overwrite):
    """Build report.html, report.md, figures/ and scene.glb for the plan in DIRECTORY.

    The report opens with the plan's verdict (the one of verify/verify.json when
    `wrenchplan verify` has run), the verification numbers and any input changed since the
    solve. Written into DIRECTORY (or --out), atomically; an existing report is replaced
    only with --overwrite. Prints the path of report.html. Exit code 0: written, 2: bad
    input (nothing written), 3: internal failure.
    """
    from ..api import build_report

    files = build_report(Path(directory), None if out is None else Path(out), overwrite)
    html = next(f for f in files if f.name == "report.html")
    click.echo(str(html))
