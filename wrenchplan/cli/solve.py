"""``wrenchplan solve TASK``: Algorithm 1 from a task file to a checked plan."""

from __future__ import annotations

import sys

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
    from ..api import solve_and_write
    from ..io.results import dumps
    from .format import plan_table, unreachable_table

    run = solve_and_write(task, out, overwrite, formats=formats, with_report=with_report, with_verify=with_verify)
    if as_json:
        click.echo(dumps(run.summary))
    elif run.unreachable:
        click.echo(unreachable_table(run.record, run.out, with_verify))
    else:
        click.echo(plan_table(run.record, run.out))
    sys.exit(0 if run.accepted else 1)
