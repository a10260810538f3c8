"""``wrenchplan map TASK --vary KEY=START:STOP:STEP ... --out DIR``: a feasibility map."""

from __future__ import annotations

import os
import re
import shlex
import sys
import time

import click

from ..map.point import THREAD_VARS
from .options import library_errors, out_option, overwrite_option, verbosity_options


class ProgressLine:
    """Points done / total, feasible so far and the ETA on stderr (one rewritten line on a
    terminal, a line per 5 % otherwise); silent with ``-q``."""

    def __init__(self, total: int, already: int, quiet: bool) -> None:
        self.total, self.already, self.quiet = total, already, quiet
        self.t0 = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.last_pct = -1

    def __call__(self, record, done, total, counts) -> None:
        if self.quiet:
            return
        now_done = done - self.already
        elapsed = time.monotonic() - self.t0
        eta = elapsed / now_done * (total - done) if now_done else float("nan")
        text = (f"map: {done}/{total} points, {counts['feasible']} feasible, "
                f"{counts['unreachable']} unreachable, {counts['error']} errors, "
                f"ETA {eta:5.0f} s" if eta == eta else f"map: {done}/{total} points")
        pct = int(100 * done / total) // 5
        if self.tty:
            click.echo("\r" + text + " " * 4, err=True, nl=done == total)
        elif pct != self.last_pct or done == total:
            click.echo(text, err=True)
        self.last_pct = pct


def _command_line(ctx) -> str:
    """The command as typed (``wrenchplan map ...``), for the map's provenance."""
    args = sys.argv[1:]
    if "map" in args:
        args = args[args.index("map") + 1:]
    return " ".join([ctx.command_path] + [shlex.quote(a) for a in args])


@click.command("map")
@click.argument("task", type=click.Path(dir_okay=False))
@click.option("--vary", "varies", multiple=True, metavar="KEY=START:STOP:STEP",
              help="A task-file key to vary (dotted: task.position.y, support.point.x, contact.mu, "
                   "wrench_set.scale); STOP inclusive. Repeat for more axes.")
@out_option
@overwrite_option
@click.option("--workers", type=click.IntRange(min=1), default=None, help="Local worker processes [default: CPU count].")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="Run on a dask.distributed cluster (tcp://host:8786).")
@click.option("--keep-plans", is_flag=True, help="Also write a results folder per point (DIR/plans/<index>).")
@click.option("--no-warm-start", is_flag=True, help="Solve every point cold (no start from a neighbour's q*).")
@click.option("--max-points", type=click.IntRange(min=1), default=2000, show_default=True, help="Refuse larger grids.")
@verbosity_options
@click.pass_context
@library_errors
def map_cmd(ctx, task, varies, out, overwrite, workers, scheduler, keep_plans, no_warm_start, max_points):
    """Solve TASK at every point of a grid of varied keys: a feasibility map.

    Writes DIR/map.nc (an xarray Dataset: status, min slack and binding constraint, q*,
    K_a*, f_c*, contact point per point), DIR/map.png and one JSON per point in
    DIR/points/ as it completes. Rerunning the same command resumes; Ctrl-C keeps what is
    done (map.nc marked partial=1). Exit 0: map complete, 2: bad input, 130: interrupted.
    """
    for var in THREAD_VARS:  # one BLAS thread per worker (before numpy is imported)
        os.environ.setdefault(var, "1")
    from ..api import feasibility_map

    if out is None:
        raise click.UsageError("--out DIR is required")
    if workers is not None and scheduler:
        raise click.UsageError("give --workers or --scheduler, not both")
    if scheduler is not None and not re.fullmatch(r"[a-z][a-z0-9+.-]*://\S+|[^\s:/]+:\d+", scheduler):
        raise click.BadParameter(f"'{scheduler}' is not a scheduler address (tcp://HOST:PORT or HOST:PORT)",
                                 param_hint="--scheduler")
    quiet = bool(ctx.find_root().obj and ctx.find_root().obj.get("quiet")) or bool(ctx.obj and ctx.obj.get("quiet"))

    def start(total: int, already: int) -> ProgressLine:
        if already and not quiet:
            click.echo(f"map: resuming, {already} of {total} points already done", err=True)
        return ProgressLine(total, already, quiet)

    outcome = feasibility_map(task, varies, out, overwrite, workers, scheduler, warm_start=not no_warm_start,
                              keep_plans=keep_plans, max_points=max_points, command=_command_line(ctx), start=start)
    c = outcome.counts
    summary = (f"{outcome.map_file}: {outcome.done}/{outcome.total} points "
               f"({c['feasible']} feasible, {c['infeasible']} infeasible, {c['unreachable']} unreachable, "
               f"{c['error']} errors), {outcome.solved_now} solved in {outcome.elapsed:.1f} s")
    if outcome.interrupted:
        click.echo(f"interrupted; partial map written (partial=1): {summary}", err=True)
        sys.exit(130)
    click.echo(summary)
