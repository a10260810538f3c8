"""``wrenchplan check-polytope TASK STATE``: the inclusion check of one state."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..check import check_files
from ..io.atomic import atomic_output_dir, check_writable
from ..io.meshes import FORMATS, write_polytope_meshes
from ..io.results import check_summary, dumps
from .format import check_table
from .options import json_option, library_errors, out_option, overwrite_option


@click.command("check-polytope")
@click.argument("task", type=click.Path(dir_okay=False))
@click.argument("state", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--no-contact", is_flag=True, help="Analyse without the support contact (thesis Fig. 3.8).")
@click.option("--formats", default="ply,stl,glb", show_default=True, help="Mesh formats, comma separated.")
@library_errors
def check_polytope(task, state, out, overwrite, as_json, no_contact, formats):
    """Check that the desired wrench set of TASK fits the feasible set at STATE.

    STATE is a solution.json written by `wrenchplan solve` or a YAML/JSON file with
    q, tau_a, f_c and K_a. Exit code 0: feasible, 1: infeasible, 2: bad input.
    """
    fmts = [f.strip().lower() for f in formats.split(",") if f.strip()]
    bad = [f for f in fmts if f not in FORMATS]
    if bad or not fmts:
        raise click.BadParameter(f"unknown format(s) {bad}; valid: {', '.join(FORMATS)}", param_hint="--formats")
    if out is not None:
        check_writable(Path(out), overwrite)
    result = check_files(Path(task), Path(state), with_contact=not no_contact)
    summary = check_summary(result)
    if out is not None:
        with atomic_output_dir(Path(out), overwrite) as tmp:
            summary["meshes"] = write_polytope_meshes(result.mesh_polytopes().values(), tmp, fmts)
            (tmp / "check.json").write_text(dumps(summary), encoding="utf-8")
    click.echo(dumps(summary) if as_json else check_table(summary))
    sys.exit(0 if summary["feasible"] else 1)
