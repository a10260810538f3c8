"""``wrenchplan solve TASK``: Algorithm 1 from a task file to a checked plan."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .options import formats_option, json_option, library_errors, out_option, overwrite_option, verbosity_options


@click.command("solve")
@click.argument("task", type=click.Path(dir_okay=False))
@out_option
@overwrite_option
@json_option
@click.option("--report", "with_report", is_flag=True, help="Build the HTML/Markdown report after the solve.")
@click.option("--verify", "with_verify", is_flag=True,
              help="Also verify the plan (nonlinear statics and closed-loop simulation, default settings of "
                   "`wrenchplan verify --simulate`) into DIR/verify; the exit code follows the joined verdict.")
@formats_option
@verbosity_options
@library_errors
def solve(task, out, overwrite, as_json, with_report, with_verify, formats):
    """Find q*, tau_a*, f_c* (3.33) and K_a* (3.34) for TASK and check the plan.

    Writes solution.json, inputs/ (copies of the task, robot spec and URDF) and the meshes
    of W_e^d, W_e^tau, W_e^c, W_e to --out (default reports/<task name>/), atomically.
    With --verify the plan is then verified (DIR/verify) and the verdict is the joined one
    (verified / fails-nonlinear / fails-simulation). Exit code 0: feasible (verified) plan,
    1: no feasible plan found (the plan is still written, with its binding constraints), its
    verification failed, or the targets are unreachable (DIR/unreachable.json: the best IK
    configuration and the diagnosed cause, naming the key at fault), 2: bad input, 3:
    numerical or internal failure.
    """
    from ..api import build_report, load_task, verify, write_solution, write_unreachable, write_verification
    from ..errors import UnreachableError
    from ..io.atomic import check_writable, default_out
    from ..progress import progress
    from ..io.results import dumps
    from ..algorithm import solve_task
    from .format import plan_table, unreachable_table

    task_spec, model = load_task(Path(task))
    out_dir = Path(out) if out is not None else default_out("reports", task_spec.name)
    check_writable(out_dir, overwrite)
    try:
        plan = solve_task(task_spec, model)
    except UnreachableError as exc:  # a diagnosed negative verdict: its folder, exit 1
        if exc.diagnosis is None:
            raise
        record = write_unreachable(exc, out_dir, overwrite=overwrite)
        if with_report:
            build_report(out_dir, overwrite=True)
        summary = {k: record[k] for k in ("task_name", "status", "verdict", "feasible", "message")}
        summary.update(causes=record["diagnosis"]["causes"], out=str(out_dir))
        click.echo(dumps(summary) if as_json else unreachable_table(record, out_dir, with_verify))
        sys.exit(1)
    record = write_solution(plan, out_dir, overwrite=overwrite, formats=formats, report=with_report and not with_verify)
    verdict = plan.verdict
    if with_verify:
        progress("verify: nonlinear statics and closed-loop simulation of the plan")
        result = verify(out_dir, simulate=True)
        write_verification(result, out_dir / "verify", overwrite=True)
        verdict = result.verdict
        record["verdict"] = verdict.to_dict()
        if with_report:
            build_report(out_dir, overwrite=True)
    summary = {k: record[k] for k in ("task_name", "verdict", "feasible", "min_slack", "binding", "timings", "evaluations")}
    summary["feasible"] = verdict.accepted
    summary["out"] = str(out_dir)
    summary["unoptimized"] = {k: record["unoptimized"][k] for k in ("verdict", "min_slack", "binding")}
    click.echo(dumps(summary) if as_json else plan_table(record, out_dir))
    sys.exit(0 if verdict.accepted else 1)
