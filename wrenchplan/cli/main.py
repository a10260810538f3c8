"""The ``wrenchplan`` command group.

Subcommands are imported only when they run (``wrenchplan --help`` imports none of the
numerical stack): :class:`LazyGroup` maps each name to ``module:function``. It is also where
every usage error of every command (a bad option value, a missing argument, an unknown
option or command) becomes one line, ``Error: <message naming the option>``, exit code 2,
instead of click's usage block: in a fresh process and on the warm server alike (both run
``cli.main``).
"""

from __future__ import annotations

import importlib

import click

from .. import __version__
from .options import BadInput, set_verbosity

COMMANDS = {
    "solve": ("wrenchplan.cli.solve", "solve", "Find q*, K_a* for a task and check the plan."),
    "check-polytope": ("wrenchplan.cli.check_polytope", "check_polytope", "Check that W_e^d fits W_e at a state."),
    "verify": ("wrenchplan.cli.verify", "verify", "Check a solved plan beyond its linearization."),
    "report": ("wrenchplan.cli.report", "report", "HTML/Markdown report of a solution folder."),
    "robot": ("wrenchplan.cli.robot", "robot", "Load a robot spec: joint table, frames, mass, picture."),
    "map": ("wrenchplan.cli.map", "map_cmd", "Feasibility map: solve a task over a grid of task-file values."),
    "simulate": ("wrenchplan.cli.simulate", "simulate", "Chapter 2: simulate the mast telerobot in a scenario."),
    "modes": ("wrenchplan.cli.modes", "modes", "Chapter 2: mast modes (POD) and IMU placement and estimation."),
    "serve": ("wrenchplan.cli.server", "serve", "Keep a warm process that runs commands for WRENCHPLAN_SERVER clients."),
}


def one_line(exc: click.UsageError) -> BadInput:
    """A click usage error as one line naming the option or argument (exit code 2)."""
    return BadInput(" ".join(exc.format_message().split()))


class LazyGroup(click.Group):
    """A group whose commands are imported on first use; usage errors are one line."""

    def make_context(self, info_name, args, parent=None, **extra):
        try:  # the group's own options (wrenchplan --bogus)
            return super().make_context(info_name, args, parent, **extra)
        except click.exceptions.NoArgsIsHelpError:  # bare `wrenchplan`: the help, as click shows it
            raise
        except click.UsageError as exc:
            raise one_line(exc) from None

    def invoke(self, ctx):
        try:  # an unknown command, a subcommand's parsing, and BadParameter raised by a command
            return super().invoke(ctx)
        except click.exceptions.NoArgsIsHelpError:
            raise
        except click.UsageError as exc:
            raise one_line(exc) from None

    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, attr, _ = COMMANDS[name]
        return getattr(importlib.import_module(module), attr)

    def format_commands(self, ctx, formatter):
        rows = [(name, COMMANDS[name][2]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup)
@click.version_option(__version__, prog_name="wrenchplan")
@click.option("-v", "--verbose", count=True, help="More detail on stderr (-vv: debug). Also accepted after the command.")
@click.option("-q", "--quiet", is_flag=True, help="No progress on stderr. Also accepted after the command.")
@click.pass_context
def cli(ctx, verbose: int, quiet: bool) -> None:
    """Task-wrench feasibility planning for a dual-arm robot on a flexible base.

    Wrenches are applied by the robot on the environment, in the world frame
    (see the README and docs/method.md). Exit codes: 0 success, 1 negative verdict,
    2 bad input, 3 numerical or internal failure.
    """
    obj = ctx.ensure_object(dict)
    obj["quiet"] = quiet
    set_verbosity(verbose, quiet)


def main() -> None:  # console-script entry point
    """Run the command here, or on a warm ``wrenchplan serve`` process when
    ``$WRENCHPLAN_SERVER`` names one (:mod:`wrenchplan.cli.client`)."""
    import sys

    from .client import delegate

    code = delegate(sys.argv[1:])
    if code is not None:
        sys.exit(code)
    cli()
