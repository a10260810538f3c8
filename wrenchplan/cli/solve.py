"""``wrenchplan solve TASK``: Algorithm 1 from a task file to a checked plan."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..io.atomic import atomic_output_dir, check_writable
from ..io.meshes import FORMATS
from ..io.results import dumps
from ..io.solution_file import write_plan
from ..io.task_file import read_task
from ..solve import solve_file
from .format import plan_table
from .options import json_option, library_errors, out_option, overwrite_option


@click.command("solve")
@click.argument("task", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--report", "with_report", is_flag=True, help="Build the HTML/Markdown report after the solve.")
@click.option("--formats", default="ply,stl,glb", show_default=True, help="Mesh formats, comma separated.")
@library_errors
def solve(task, out, overwrite, as_json, with_report, formats):
    """Find q*, tau_a*, f_c* (3.33) and K_a* (3.34) for TASK and check the plan.

    Writes solution.json and the meshes of W_e^d, W_e^tau, W_e^c, W_e to --out
    (default reports/<task name>/), atomically. Exit code 0: feasible plan,
    1: no feasible plan found (the plan is still written, with its binding constraints),
    2: bad input.
    """
    fmts = [f.strip().lower() for f in formats.split(",") if f.strip()]
    if not fmts or any(f not in FORMATS for f in fmts):
        raise click.BadParameter(f"valid formats: {', '.join(FORMATS)}", param_hint="--formats")
    spec = read_task(Path(task))
    out_dir = Path(out) if out is not None else Path("reports") / spec.name
    check_writable(out_dir, overwrite)
    plan = solve_file(Path(task))
    with atomic_output_dir(out_dir, overwrite) as tmp:
        record = write_plan(plan, tmp, fmts)
        if with_report:
            from ..report.build import build_report

            build_report(tmp)
    summary = {k: record[k] for k in ("task_name", "verdict", "feasible", "min_slack", "binding", "timings", "evaluations")}
    summary["out"] = str(out_dir)
    summary["unoptimized"] = {k: record["unoptimized"][k] for k in ("feasible", "min_slack", "binding")}
    click.echo(dumps(summary) if as_json else plan_table(record, out_dir))
    sys.exit(0 if record["feasible"] else 1)
