"""Shared click options and the error boundary of every command.

Exit codes (every command): 0 success (feasible / verified / written), 1 a negative verdict,
2 bad input, 3 a numerical or internal failure (message on stderr, no traceback), 130 Ctrl-C.
"""

from __future__ import annotations

import functools
import logging
import sys
import traceback

import click

from ..io.atomic import WRITTEN, begin_command
from ..progress import PROGRESS
from ..errors import InputError, NumericalError, OutputExists, SolverError, WrenchplanError

log = logging.getLogger("wrenchplan")
MESH_FORMATS = ("ply", "stl", "glb")


class BadInput(click.ClickException):
    """A user error: one line, exit code 2."""

    exit_code = 2


class Failure(click.ClickException):
    """A numerical, solver or internal failure: one line, exit code 3."""

    exit_code = 3


def library_errors(func):
    """Turn wrenchplan errors into one-line click errors, never a traceback: input errors and
    a file that cannot be read or written (an ``OSError`` naming a path: permissions, a file
    where a folder is due, a damaged NetCDF) exit 2, numerical/solver failures and unexpected
    exceptions exit 3 (``-v -v`` logs the traceback of an unexpected one)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        begin_command()
        try:
            return func(*args, **kwargs)
        except OutputExists as exc:
            raise BadInput(f"{exc.file}: {exc.reason.split(';')[0]}; pass --overwrite to replace it") from None
        except InputError as exc:
            raise BadInput(str(exc)) from None
        except (NumericalError, SolverError) as exc:
            raise Failure(f"numerical failure: {exc}") from None
        except WrenchplanError as exc:
            raise BadInput(str(exc)) from None
        except KeyboardInterrupt:
            click.echo(interrupted_message(), err=True)
            sys.exit(130)
        except OSError as exc:
            if exc.filename is None:  # not about a path: a backend failure
                log.debug("%s", traceback.format_exc())
                raise Failure(f"internal error ({type(exc).__name__}): {exc}") from None
            raise BadInput(f"{exc.filename}: {exc.strerror or exc} (cannot read or write it: check the path and "
                           "its permissions)") from None
        except (click.ClickException, click.exceptions.Exit, SystemExit):
            raise
        except Exception as exc:  # a bug or a backend failure: say so in one line, exit 3
            log.debug("%s", traceback.format_exc())
            raise Failure(f"internal error ({type(exc).__name__}): {exc}") from None

    return wrapper


def interrupted_message() -> str:
    """What Ctrl-C leaves: the outputs moved into place before it (``solve --verify``
    interrupted in the verification keeps the plan), or nothing."""
    if not WRITTEN:
        return "interrupted; no output written"
    return ("interrupted; written before the interrupt (complete): " + ", ".join(map(str, WRITTEN))
            + "; the step that was running wrote nothing")


def set_verbosity(verbose: int, quiet: bool) -> None:
    """``-q``: warnings only; default: progress; ``-v``: per-stage detail; ``-vv``: debug."""
    level = logging.WARNING if quiet else (logging.DEBUG if verbose > 1 else (logging.INFO if verbose else PROGRESS))
    root = logging.getLogger("wrenchplan")
    root.setLevel(level)
    if not any(isinstance(h, _StderrHandler) for h in root.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("%(message)s"))
        root.addHandler(handler)
    root.propagate = False


class _StderrHandler(logging.StreamHandler):
    """Writes to whatever ``sys.stderr`` is at the time of the message (click's test runner
    and notebooks replace it)."""

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):  # StreamHandler.__init__ assigns it
        pass


def _verbosity_callback(ctx, param, value):
    obj = ctx.ensure_object(dict)  # the root's dict: an absent option must not undo `wrenchplan -q CMD`
    if value:
        obj[param.name] = value
    if param.name == "quiet" and value:
        set_verbosity(0, True)
    elif param.name == "verbose" and value:
        set_verbosity(value, obj.get("quiet", False))
    return value


def verbosity_options(func):
    """``-v``/``-q`` accepted after the subcommand too (``wrenchplan solve T.yaml -q``)."""
    func = click.option("-q", "--quiet", is_flag=True, expose_value=False, is_eager=True,
                        callback=_verbosity_callback, help="No progress on stderr.")(func)
    func = click.option("-v", "--verbose", count=True, expose_value=False, is_eager=True,
                        callback=_verbosity_callback, help="More detail on stderr (-vv: debug).")(func)
    return func


def _formats(ctx, param, value):
    fmts = [f.strip().lower() for f in value.split(",") if f.strip()]
    bad = [f for f in fmts if f not in MESH_FORMATS]
    if bad or not fmts:
        raise click.BadParameter(f"unknown format(s) {bad or [value]}; valid: {', '.join(MESH_FORMATS)}")
    return tuple(fmts)


formats_option = click.option("--formats", default="ply,stl,glb", show_default=True, callback=_formats,
                              help="Mesh formats, comma separated (ply, stl, glb).")
out_option = click.option("--out", "out", type=click.Path(file_okay=False), default=None, help="Output directory.")
overwrite_option = click.option("--overwrite", is_flag=True, help="Replace an existing output directory.")
json_option = click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON on stdout.")
