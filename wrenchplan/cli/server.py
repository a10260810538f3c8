"""``wrenchplan serve``: a warm process that runs wrenchplan commands for the CLI.

The server imports the numerical stack once, listens on a Unix socket in a private folder
(mode 0700, with a random key for the handshake of :mod:`multiprocessing.connection`) and
runs one request at a time exactly as a fresh ``wrenchplan`` process would: in the client's
working folder, with its environment and umask, warnings reset, and the output sent back as
it is written. Clients are :mod:`wrenchplan.cli.client` (``$WRENCHPLAN_SERVER``); the
handshake and the request, bounded in time and checked, are :mod:`wrenchplan.cli.server_gate`.
"""

from __future__ import annotations

import contextlib
import io
import os
import secrets
import signal
import sys
import traceback
import warnings
from pathlib import Path

import click

from .client import KEY, SOCKET, default_folder, fingerprint, private
from .options import BadInput, verbosity_options

#: what a solve imports, loaded before the socket opens (the point of the server)
WARM = ("wrenchplan.api", "wrenchplan.solve.algorithm", "wrenchplan.report.build", "wrenchplan.cli.solve",
        "wrenchplan.cli.verify", "wrenchplan.cli.check_polytope", "wrenchplan.cli.report", "scipy.optimize", "trimesh")


LOCK = "server.lock"
#: what a server leaves in its folder while it runs (the lock file stays)
FILES = (SOCKET, KEY)


class _Pipe(io.RawIOBase):
    """A writable stream whose bytes go to the client as ``(tag, bytes)`` messages. When the
    client is gone, the first write raises KeyboardInterrupt (the command stops as on Ctrl-C,
    leaving nothing half-written) and later writes are dropped."""

    def __init__(self, conn, tag: str) -> None:
        super().__init__()
        self.conn, self.tag, self.broken = conn, tag, False

    def writable(self) -> bool:
        return True

    def write(self, b) -> int:
        if not self.broken:
            try:
                self.conn.send((self.tag, bytes(b)))
            except OSError:
                self.broken = True
                raise KeyboardInterrupt("client gone") from None
        return len(b)


def _text(conn, tag: str) -> io.TextIOWrapper:
    return io.TextIOWrapper(_Pipe(conn, tag), encoding="utf-8", errors="replace", line_buffering=True,
                            write_through=True)


class _Busy:
    """The running request's connection. The connection is in O_ASYNC mode: a message from the
    client (its Ctrl-C: ``("interrupt", None)``) or its end (the client died) raises SIGIO here,
    and :meth:`on_io` interrupts that request's command only. SIGINT or SIGTERM to the server
    interrupts it too and then stops the server."""

    conn = None
    stopping = False

    @classmethod
    def on_io(cls, signum, frame) -> None:
        conn = cls.conn
        if conn is None:
            return
        try:
            if not conn.poll(0):
                return  # writable again, not a message
            conn.recv_bytes(1 << 16)  # whatever it says (garbage too) means: stop
        except Exception:
            pass  # the client is gone, or said something too long: stop as well
        cls.conn = None
        raise KeyboardInterrupt("interrupted by the client")

    @classmethod
    def stop(cls, signum, frame) -> None:
        cls.stopping = True
        raise KeyboardInterrupt("server stopped")


def _watch(conn) -> None:
    """Deliver SIGIO to this process when ``conn`` has something to read (or ends)."""
    import fcntl

    fd = conn.fileno()
    fcntl.fcntl(fd, fcntl.F_SETOWN, os.getpid())
    fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) | os.O_ASYNC)


def run_request(request: dict, out, err) -> int:
    """Run one ``wrenchplan`` command in this process as a fresh one would; its exit code."""
    from .main import cli

    cwd, env, umask = os.getcwd(), dict(os.environ), os.umask(request["umask"])
    code = 0
    try:
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            try:
                cli.main(args=request["argv"], prog_name="wrenchplan", standalone_mode=True)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except KeyboardInterrupt:
                code = 130
            except BaseException:  # a bug outside every command's error boundary
                err.write(f"internal error in the server:\n{traceback.format_exc()}")
                code = 3
            finally:
                _Busy.conn = None
                out.flush()
                err.flush()
    finally:
        os.chdir(cwd)
        os.environ.clear()
        os.environ.update(env)
        os.umask(umask)
    return code


def _handle(conn, request: dict) -> None:
    """Run a checked request (:func:`wrenchplan.cli.server_gate.check`) for its client."""
    conn.send(("ready", os.getpid()))
    try:
        _Busy.conn = conn
        _watch(conn)
        if conn.poll(0):  # interrupted before the watch began
            _Busy.on_io(None, None)
        code = run_request(request, _text(conn, "out"), _text(conn, "err"))
    except KeyboardInterrupt:  # an interrupt in the instants around the command: its code is 130
        code = 130
    finally:
        _Busy.conn = None
    with contextlib.suppress(OSError):
        conn.send(("exit", code))


def _private_folder(folder: Path) -> None:
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError as exc:
        raise BadInput(f"{folder}: cannot make the server folder ({exc.strerror or exc})") from None
    unsafe = private(folder)
    if unsafe:
        raise BadInput(f"{folder}: not a safe server folder: {unsafe}; choose another with --folder")


def _lock(folder: Path) -> int:
    """An exclusive lock held for the server's lifetime (a second ``serve`` there is refused)."""
    import fcntl

    fd = os.open(folder / LOCK, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise BadInput(f"{folder}: a server already runs there") from None
    return fd


@click.command("serve")
@verbosity_options
@click.option("--folder", type=click.Path(file_okay=False), default=None,
              help="Folder of the socket and key (default $XDG_RUNTIME_DIR/wrenchplan or /tmp/wrenchplan-UID); "
                   "clients find it through WRENCHPLAN_SERVER=FOLDER (or =1 for the default).")
def serve(folder):
    """Keep the numerical stack imported and run solve, check-polytope, verify, report, robot,
    simulate and modes for clients that set WRENCHPLAN_SERVER (one at a time). Ctrl-C stops it."""
    import importlib

    from .server_gate import Gate

    path = Path(folder).expanduser() if folder else default_folder()
    _private_folder(path)
    lock = _lock(path)  # held until this process ends
    for name in WARM:
        importlib.import_module(name)
    own = fingerprint()
    for name in FILES:  # a dead server's (the lock says none is alive)
        (path / name).unlink(missing_ok=True)
    key = secrets.token_bytes(32)
    fd = os.open(path / KEY, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(key)
    try:
        gate = Gate(str(path / SOCKET), key, own)
    except OSError as exc:  # e.g. a socket path over the 107 bytes AF_UNIX allows
        (path / KEY).unlink(missing_ok=True)
        os.close(lock)
        raise BadInput(f"{path / SOCKET}: cannot listen there ({exc.strerror or exc}); choose a shorter --folder") from None
    signal.signal(signal.SIGIO, _Busy.on_io)
    signal.signal(signal.SIGINT, _Busy.stop)
    signal.signal(signal.SIGTERM, _Busy.stop)
    click.echo(f"wrenchplan server (pid {os.getpid()}) at {path}; clients: WRENCHPLAN_SERVER={path}", err=True)
    try:
        while not _Busy.stopping:
            conn, request = gate.next()
            with conn:
                try:
                    _handle(conn, request)
                except KeyboardInterrupt:
                    if _Busy.stopping:
                        raise
                except Exception:  # this connection failed (its client went away, ...): serve on
                    pass
    except KeyboardInterrupt:
        pass
    finally:
        gate.close()
        for name in FILES:
            (path / name).unlink(missing_ok=True)
    os.close(lock)
    click.echo("wrenchplan server stopped", err=True)
    sys.exit(0)
