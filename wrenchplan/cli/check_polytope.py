"""``wrenchplan check-polytope``: the inclusion check of one state."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .options import formats_option, json_option, library_errors, out_option, overwrite_option, verbosity_options


@click.command("check-polytope")
@click.argument("task", type=click.Path())
@click.argument("state", type=click.Path(dir_okay=False), required=False)
@out_option
@overwrite_option
@json_option
@click.option("--no-contact", is_flag=True, help="Analyse without the support contact (thesis Fig. 3.8).")
@click.option("--state-name", type=click.Choice(["optimized", "unoptimized"]), default="optimized", show_default=True,
              help="With a results folder: which of its states to check.")
@formats_option
@verbosity_options
@library_errors
def check_polytope(task, state, out, overwrite, as_json, no_contact, state_name, formats):
    """Check that the desired wrench set fits the feasible set at a state.

    Either TASK STATE, with STATE a solution.json or a YAML/JSON file with q, tau_a, f_c and
    K_a; or one results folder DIR written by `wrenchplan solve` (its own task, robot and
    state, from DIR/inputs/, wherever the folder now is). Exit code 0: feasible,
    1: infeasible, 2: bad input, 3: numerical failure.
    """
    from ..api import check_and_write
    from ..io.results import dumps
    from .format import check_table

    if state is None:
        if not Path(task).is_dir():
            raise click.UsageError("give TASK STATE, or one results folder DIR")
    elif Path(task).is_dir():
        raise click.BadParameter("is a folder; give a task file (or the folder alone)", param_hint="TASK")
    summary, accepted = check_and_write(task, state, out, overwrite, with_contact=not no_contact,
                                        state_name=state_name, formats=formats)
    click.echo(dumps(summary) if as_json else check_table(summary))
    sys.exit(0 if accepted else 1)
