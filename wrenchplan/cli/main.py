"""The ``wrenchplan`` command group."""

from __future__ import annotations

import logging

import click

from .. import __version__
from .check_polytope import check_polytope
from .report import report
from .solve import solve
from .verify import verify


@click.group()
@click.version_option(__version__, prog_name="wrenchplan")
@click.option("-v", "--verbose", count=True, help="More progress on stderr.")
@click.option("-q", "--quiet", is_flag=True, help="No progress on stderr.")
def cli(verbose: int, quiet: bool) -> None:
    """Task-wrench feasibility planning for a dual-arm robot on a flexible base.

    Wrenches are applied by the robot on the environment, in the world frame
    (see the README and METHOD.md).
    """
    level = logging.WARNING if quiet else (logging.DEBUG if verbose > 1 else logging.INFO)
    logging.basicConfig(level=level, format="%(message)s")


cli.add_command(check_polytope)
cli.add_command(solve)
cli.add_command(verify)
cli.add_command(report)


def main() -> None:  # console-script entry point
    cli()
