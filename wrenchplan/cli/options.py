"""Shared click options and the error boundary of every command."""

from __future__ import annotations

import functools
import logging
import sys

import click

from ..errors import InputError, NumericalError, WrenchplanError

log = logging.getLogger("wrenchplan")


class BadInput(click.ClickException):
    """A user error: one line, exit code 2."""

    exit_code = 2


def library_errors(func):
    """Turn wrenchplan errors into one-line click errors (exit 2), never a traceback."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except (InputError, NumericalError) as exc:
            raise BadInput(str(exc)) from None
        except WrenchplanError as exc:
            raise BadInput(str(exc)) from None
        except KeyboardInterrupt:
            click.echo("interrupted; no output written", err=True)
            sys.exit(130)

    return wrapper


out_option = click.option("--out", "out", type=click.Path(file_okay=False), default=None, help="Output directory.")
overwrite_option = click.option("--overwrite", is_flag=True, help="Replace an existing output directory.")
json_option = click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON on stdout.")
