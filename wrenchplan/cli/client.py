"""The client side of ``wrenchplan serve``: hand a command to a warm server process.

Used by :func:`wrenchplan.cli.main.main` when ``$WRENCHPLAN_SERVER`` is set. A fresh
interpreter spends 1.2-1.9 s here importing numpy, scipy.spatial, pinocchio, coal and trimesh
before it solves anything (issue 11); a server (:mod:`wrenchplan.cli.server`) has them
imported already, so the client only sends its arguments, working folder, environment and
umask, relays the output and exits with the command's code. Standard library only (no
numerical import), so that the client starts in about 0.1 s.

``WRENCHPLAN_SERVER`` is ``1`` (or ``on``/``auto``: the default folder, see
:func:`default_folder`) or the folder given to ``wrenchplan serve --folder``; ``0``/``off``
or unset: no server. When no server answers, or it runs other code than this client (the
source files changed since it started), the command runs here, after one line on stderr.
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path
from typing import List, Optional, Sequence

ENV = "WRENCHPLAN_SERVER"
#: commands a server runs; ``map`` (its own pool or Dask cluster) and ``serve`` always run here
DELEGATED = frozenset({"solve", "check-polytope", "verify", "report", "robot", "simulate", "modes"})
SOCKET, KEY = "server.sock", "server.key"
_TOP_FLAGS = frozenset({"-q", "--quiet", "-v", "--verbose"})


def default_folder() -> Path:
    """``$XDG_RUNTIME_DIR/wrenchplan`` if that is set, else ``<tmp>/wrenchplan-<uid>``."""
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    if runtime:
        return Path(runtime) / "wrenchplan"
    import tempfile

    return Path(tempfile.gettempdir()) / f"wrenchplan-{os.getuid()}"


def server_folder(value: Optional[str]) -> Optional[Path]:
    """The folder named by a ``$WRENCHPLAN_SERVER`` value, or None when it says "no server"."""
    if value is None or value.strip().lower() in ("", "0", "off", "no", "false"):
        return None
    if value.strip().lower() in ("1", "on", "auto", "yes", "true"):
        return default_folder()
    return Path(value).expanduser()


def fingerprint() -> str:
    """A hash of wrenchplan's version and its source files' names, sizes and mtimes: a server
    started before an edit (or a reinstall) does not run this client's code."""
    import hashlib

    from .. import __version__

    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256(__version__.encode())
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        h.update(f"{path.relative_to(root)}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def command_of(argv: Sequence[str]) -> Optional[str]:
    """The subcommand of a ``wrenchplan`` argument list (after the group's -q/-v flags)."""
    for arg in argv:
        if arg in _TOP_FLAGS or (arg.startswith("-v") and set(arg[1:]) == {"v"}):
            continue
        return None if arg.startswith("-") else arg
    return None


def _note(message: str) -> None:
    sys.stderr.write(f"wrenchplan: {message}\n")
    sys.stderr.flush()


def private(folder: Path) -> Optional[str]:
    """Why ``folder`` is not a safe server folder (a symlink, not yours, open to others), or None."""
    import stat

    try:
        st = os.lstat(folder)
    except OSError as exc:
        return f"cannot read it ({exc.strerror})"
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
        return "it is not a folder (a symlink?)"
    if st.st_uid != os.getuid() or stat.S_IMODE(st.st_mode) & 0o077:
        return f"it must be yours with mode 0700 (it is {stat.S_IMODE(st.st_mode):o})"
    return None


def _read_key(path: Path) -> bytes:
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(f.fileno())
        if st.st_uid != os.getuid() or st.st_mode & 0o077:
            raise PermissionError(f"{path} is not yours alone")
        return f.read()


def delegate(argv: List[str], environ=os.environ, fp: Optional[str] = None) -> Optional[int]:
    """Run ``wrenchplan ARGV`` on the server named by ``$WRENCHPLAN_SERVER``; its exit code,
    or None when the command is to run in this process."""
    folder = server_folder(environ.get(ENV))
    if folder is None or command_of(argv) not in DELEGATED:
        return None
    if not (folder / SOCKET).exists():
        _note(f"no server at {folder} (${ENV}); running here. Start one with `wrenchplan serve`")
        return None
    unsafe = private(folder)
    if unsafe:
        _note(f"{folder} is not a safe server folder: {unsafe}; running here")
        return None
    from multiprocessing.connection import Client

    try:
        key = _read_key(folder / KEY)
        conn = Client(str(folder / SOCKET), family="AF_UNIX", authkey=key)
    except KeyboardInterrupt:  # Ctrl-C while the server is busy with another client
        _note("interrupted while waiting for the server; nothing ran")
        return 130
    except (OSError, EOFError) as exc:
        _note(f"the server at {folder} does not answer ({type(exc).__name__}: {exc}); running here")
        return None
    except Exception as exc:  # multiprocessing.AuthenticationError and kin
        _note(f"the server at {folder} refused this client ({exc}); running here")
        return None
    umask = os.umask(0)
    os.umask(umask)
    with conn:
        try:
            conn.send({"argv": list(argv), "cwd": os.getcwd(), "env": dict(environ), "umask": umask,
                       "fingerprint": fp or fingerprint()})
            kind, value = conn.recv()
        except KeyboardInterrupt:
            _note("interrupted while waiting for the server; nothing ran")
            return 130
        except (OSError, EOFError) as exc:  # it stopped, or dropped this request: nothing ran there
            _note(f"the server at {folder} closed the connection ({type(exc).__name__}: {exc}); running here")
            return None
        if kind != "ready":  # "stale" or "refused", and why
            _note(f"{value}; running here")
            return None
        return _relay(conn)


def _relay(conn) -> int:
    """Copy the server's output to stdout/stderr until its exit code arrives. Ctrl-C here
    sends ``("interrupt", None)`` on this connection (the server stops this command only,
    which then answers like a local Ctrl-C); reads are not broken by it (no exception)."""
    streams = {"out": sys.stdout, "err": sys.stderr}

    def interrupt(signum, frame):
        try:
            conn.send(("interrupt", None))
        except OSError:
            pass

    previous = signal.signal(signal.SIGINT, interrupt)
    try:
        while True:
            try:
                kind, value = conn.recv()
            except (EOFError, OSError):
                _note("the server closed the connection before the command ended")
                return 3
            if kind == "exit":
                return int(value)
            stream = streams[kind]
            if hasattr(stream, "buffer"):
                stream.buffer.write(value)
            else:
                stream.write(value.decode("utf-8", "replace"))
            stream.flush()
    finally:
        signal.signal(signal.SIGINT, previous)
