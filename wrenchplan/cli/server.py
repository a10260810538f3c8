"""``wrenchplan serve``: a warm process that runs wrenchplan commands for the CLI.

The server imports the numerical stack once, listens on a Unix socket in a private folder
(mode 0700, with a random key for the handshake of :mod:`multiprocessing.connection`) and
runs one request at a time exactly as a fresh ``wrenchplan`` process would: in the client's
working folder, with its environment and umask, warnings reset, and the output sent back as
it is written. Clients are :mod:`wrenchplan.cli.client` (``$WRENCHPLAN_SERVER``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import secrets
import signal
import stat
import sys
import traceback
import warnings
from pathlib import Path

import click

from .client import KEY, PIDFILE, SOCKET, default_folder, fingerprint
from .options import BadInput

#: what a solve imports, loaded before the socket opens (the point of the server)
WARM = ("wrenchplan.api", "wrenchplan.algorithm", "wrenchplan.cli.solve", "wrenchplan.cli.verify",
        "wrenchplan.cli.check_polytope", "wrenchplan.cli.report", "scipy.optimize", "trimesh")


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
    """SIGUSR1 (sent by a client on Ctrl-C) interrupts the running command only; SIGINT or
    SIGTERM to the server interrupts it too and then stops the server."""

    active = False
    stopping = False

    @classmethod
    def interrupt(cls, signum, frame) -> None:
        if cls.active:
            cls.active = False
            raise KeyboardInterrupt("interrupted by the client")

    @classmethod
    def stop(cls, signum, frame) -> None:
        cls.stopping = True
        raise KeyboardInterrupt("server stopped")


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
            _Busy.active = True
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
                _Busy.active = False
                out.flush()
                err.flush()
    finally:
        os.chdir(cwd)
        os.environ.clear()
        os.environ.update(env)
        os.umask(umask)
    return code


def _handle(conn, own: str) -> None:
    request = conn.recv()
    if request.get("fingerprint") != own:
        conn.send(("stale", f"the server (pid {os.getpid()}) runs other wrenchplan code than this client; "
                            "restart it"))
        return
    conn.send(("ready", os.getpid()))
    code = run_request(request, _text(conn, "out"), _text(conn, "err"))
    with contextlib.suppress(OSError):
        conn.send(("exit", code))


def _private_folder(folder: Path) -> None:
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = folder.stat()
    except OSError as exc:
        raise BadInput(f"{folder}: cannot make the server folder ({exc.strerror or exc})") from None
    if st.st_uid != os.getuid() or stat.S_IMODE(st.st_mode) & 0o077:
        raise BadInput(f"{folder}: the server folder must be owned by you with mode 0700 "
                                   f"(it is {stat.S_IMODE(st.st_mode):o}); choose another with --folder")


def _running(folder: Path):
    """The pid of a live server in ``folder``, else None."""
    try:
        pid = int(json.loads((folder / PIDFILE).read_text())["pid"])
        os.kill(pid, 0)
        return pid
    except (OSError, ValueError, KeyError):
        return None


@click.command("serve")
@click.option("--folder", type=click.Path(file_okay=False), default=None,
              help="Folder of the socket and key (default $XDG_RUNTIME_DIR/wrenchplan or /tmp/wrenchplan-UID); "
                   "clients find it through WRENCHPLAN_SERVER=FOLDER (or =1 for the default).")
def serve(folder):
    """Keep the numerical stack imported and run solve, check-polytope, verify, report, robot,
    simulate and modes for clients that set WRENCHPLAN_SERVER (one at a time). Ctrl-C stops it."""
    import importlib
    from multiprocessing import AuthenticationError
    from multiprocessing.connection import Listener

    path = Path(folder).expanduser() if folder else default_folder()
    _private_folder(path)
    pid = _running(path)
    if pid is not None and pid != os.getpid():
        raise BadInput(f"{path}: a server already runs there (pid {pid})")
    for name in WARM:
        importlib.import_module(name)
    own = fingerprint()
    for name in (SOCKET, KEY, PIDFILE):
        (path / name).unlink(missing_ok=True)
    key = secrets.token_bytes(32)
    fd = os.open(path / KEY, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(key)
    try:
        listener = Listener(str(path / SOCKET), family="AF_UNIX", authkey=key)
    except OSError as exc:  # e.g. a socket path over the 107 bytes AF_UNIX allows
        (path / KEY).unlink(missing_ok=True)
        raise BadInput(f"{path / SOCKET}: cannot listen there ({exc.strerror or exc}); choose a shorter --folder") from None
    (path / PIDFILE).write_text(json.dumps({"pid": os.getpid()}))
    signal.signal(signal.SIGUSR1, _Busy.interrupt)
    signal.signal(signal.SIGINT, _Busy.stop)
    signal.signal(signal.SIGTERM, _Busy.stop)
    click.echo(f"wrenchplan server (pid {os.getpid()}) at {path}; clients: WRENCHPLAN_SERVER={path}", err=True)
    try:
        while True:
            try:
                conn = listener.accept()
            except (AuthenticationError, EOFError, ConnectionError):  # a failed handshake: keep serving
                continue
            with conn:
                with contextlib.suppress(OSError, EOFError):
                    _handle(conn, own)
            if _Busy.stopping:
                break
    except KeyboardInterrupt:
        pass
    finally:
        listener.close()
        for name in (SOCKET, KEY, PIDFILE):
            (path / name).unlink(missing_ok=True)
    click.echo("wrenchplan server stopped", err=True)
    sys.exit(0)
