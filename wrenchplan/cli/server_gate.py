"""The door of ``wrenchplan serve``: connections, the key handshake and the request, checked.

:class:`Gate` listens on the server's Unix socket and hands :func:`wrenchplan.cli.server.serve`
one checked request at a time. Each accepted connection is greeted in a short-lived thread of
its own, so a silent, slow or half-open connection holds up nobody else:

1. the key handshake of :mod:`multiprocessing.connection` (``deliver_challenge``, then
   ``answer_challenge``, as ``Listener.accept`` does), within :data:`HANDSHAKE_S` seconds;
2. the request frame, within :data:`REQUEST_S` seconds and at most :data:`MAX_FRAME` bytes,
   unpickled as plain data only (dict, list, str, int, ...: no class is ever looked up);
3. the request checked by :func:`check`: a client of other code (another fingerprint) gets
   ``("stale", why)``, a malformed request ``("refused", why)``; both are then closed.

Any failure in these steps (garbage, a wrong key, a timeout, a connection that ends) closes
that connection only. The steps are bounded by a receive/send timeout on the socket for every
read and write, and as a whole by a deadline at which the main thread shuts the socket down.
The command a request runs is not bounded: the timeouts are cleared before it is handed on,
and its greeting thread has ended (a command started while another connection is being greeted
finds two threads and runs its forked helpers in-process, :func:`wrenchplan.beside.can_fork`).
"""

from __future__ import annotations

import io
import os
import pickle
import queue
import select
import signal
import socket
import struct
import threading
import time
from multiprocessing.connection import Connection, answer_challenge, deliver_challenge

#: seconds for the key handshake, then for the request frame (each read and write too)
HANDSHAKE_S = REQUEST_S = 5.0
#: the largest request frame (arguments, working folder, environment) in bytes
MAX_FRAME = 8 << 20  # a real client's are under ARG_MAX, 2 MiB
#: connections greeted at once; more are closed at once (their clients run locally)
MAX_PENDING = 32
#: the keys of a request and their types (``umask`` an int in 0..0o777, not a bool)
KEYS = {"argv": list, "cwd": str, "env": dict, "umask": int, "fingerprint": str}
#: the signals the main thread handles; greeting threads never take them
_SIGNALS = {signal.SIGINT, signal.SIGTERM, signal.SIGIO}


class _Plain(pickle.Unpickler):
    """Plain data only: a pickle that names any class or function is refused."""

    def find_class(self, module, name):
        raise pickle.UnpicklingError(f"{module}.{name}: only plain data is accepted")


class Stale(ValueError):
    """The client runs other wrenchplan code than the server."""


def _text(value, what: str) -> str:
    if not isinstance(value, str):
        raise ValueError(f"{what} is a {type(value).__name__}, not a str")
    if "\0" in value:
        raise ValueError(f"{what} contains a NUL character")
    os.fsencode(value)  # UnicodeEncodeError (a ValueError) for what no OS string can hold
    return value


def check(request, own: str) -> dict:
    """``request`` if it is a well-formed request of this code (``own``: its fingerprint);
    :class:`Stale` for a client of other code, ValueError (why) for anything else."""
    if not isinstance(request, dict):
        raise ValueError(f"the request is a {type(request).__name__}, not a dict")
    fp = request.get("fingerprint")
    if isinstance(fp, str) and fp != own:
        raise Stale(f"the server (pid {os.getpid()}) runs other wrenchplan code than this client; restart it")
    if set(request) != set(KEYS):
        missing, extra = sorted(map(repr, set(KEYS) - set(request))), sorted(map(repr, set(request) - set(KEYS)))
        raise ValueError(f"the request's keys are wrong (missing: {missing}, unknown: {extra})")
    for key, kind in KEYS.items():
        if not isinstance(request[key], kind) or isinstance(request[key], bool):
            raise ValueError(f"the request's {key} is a {type(request[key]).__name__}, not a {kind.__name__}")
    for i, arg in enumerate(request["argv"]):
        _text(arg, f"argv[{i}]")
    if not os.path.isabs(_text(request["cwd"], "cwd")) or not os.path.isdir(request["cwd"]):
        raise ValueError(f"cwd {request['cwd']!r} is not an existing absolute folder")
    for name, value in request["env"].items():
        if not _text(name, "an environment name") or "=" in name:
            raise ValueError(f"environment name {name!r} is not one")
        _text(value, f"environment variable {name}")
    if not 0 <= request["umask"] <= 0o777:
        raise ValueError(f"umask {request['umask']} is not in 0..0o777")
    return request


def _timeouts(sock: socket.socket, seconds: float) -> None:
    """Receive and send timeouts on the socket itself (0: none). Its file descriptor stays
    blocking, as :class:`multiprocessing.connection.Connection` reads it with ``os.read``."""
    tv = struct.pack("ll", int(seconds), int((seconds % 1) * 1e6))
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO, tv)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDTIMEO, tv)


class Gate:
    """The listening socket at ``path`` and the requests that passed the door, in order."""

    def __init__(self, path: str, authkey: bytes, own: str) -> None:
        self.key, self.own = authkey, own  # own: this code's fingerprint
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            self.sock.bind(path)
            self.sock.listen(16)
        except OSError:
            self.sock.close()
            raise
        self.sock.setblocking(False)
        self.lock = threading.Lock()
        self.pending = {}  # socket being greeted -> its deadline (None: shut down)
        self.passed = queue.SimpleQueue()  # (connection, request, its greeting thread)
        self.wake_r, self.wake_w = os.pipe()
        self.closed = False
        os.set_blocking(self.wake_r, False)
        os.set_blocking(self.wake_w, False)

    def next(self):
        """The next ``(connection, request)`` that passed the door; waits for one."""
        while True:
            try:
                conn, request, thread = self.passed.get_nowait()
            except queue.Empty:
                pass
            else:
                thread.join(1.0)  # gone in an instant: a command then starts single-threaded
                return conn, request
            ready, _, _ = select.select([self.sock, self.wake_r], [], [], self._reap())
            if self.wake_r in ready:
                try:
                    os.read(self.wake_r, 4096)  # what is left wakes the next select at once
                except BlockingIOError:
                    pass
            if self.sock in ready:
                self._accept()

    def _reap(self):
        """Shut down the connections past their deadline; seconds to the next one (or None)."""
        now, nearest = time.monotonic(), None
        with self.lock:
            for sock, deadline in self.pending.items():
                if deadline is None:
                    continue
                if deadline <= now:
                    self.pending[sock] = None
                    try:
                        sock.shutdown(socket.SHUT_RDWR)  # its thread's read or write ends at once
                    except OSError:
                        pass
                else:
                    nearest = deadline - now if nearest is None else min(nearest, deadline - now)
        return nearest

    def _accept(self) -> None:
        try:
            sock, _ = self.sock.accept()
        except (BlockingIOError, InterruptedError, ConnectionError):
            return
        except OSError:  # out of file descriptors or memory: wait a little, keep serving
            time.sleep(0.05)
            return
        try:
            sock.setblocking(True)
            _timeouts(sock, HANDSHAKE_S)
            with self.lock:
                if len(self.pending) >= MAX_PENDING:
                    raise OSError("too many connections at once")
                self.pending[sock] = time.monotonic() + HANDSHAKE_S
            thread = threading.Thread(target=self._greet, args=(sock,), name="wrenchplan-greet", daemon=True)
            mask = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)  # inherited by the thread
            try:
                thread.start()
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        except (OSError, RuntimeError):  # no thread could start: this connection only
            with self.lock:
                self.pending.pop(sock, None)
            sock.close()

    def _greet(self, sock: socket.socket) -> None:
        """In the connection's own thread: handshake, request, check; nothing it raises
        leaves this function (a thread must not print on the served command's stderr)."""
        conn, passed = None, False
        try:
            conn = Connection(os.dup(sock.fileno()))
            deliver_challenge(conn, self.key)
            answer_challenge(conn, self.key)
            with self.lock:
                if self.pending.get(sock) is None:
                    return
                self.pending[sock] = time.monotonic() + REQUEST_S
            frame = conn.recv_bytes(MAX_FRAME)
            try:
                request = check(_Plain(io.BytesIO(frame)).load(), self.own)
            except Stale as exc:
                conn.send(("stale", str(exc)))
                return
            except Exception as exc:  # anything a pickle or the checks can raise
                conn.send(("refused", f"the server refused a malformed request ({type(exc).__name__}: {exc})"))
                return
            with self.lock:
                if self.pending.pop(sock, None) is None:
                    return  # past its deadline
            _timeouts(sock, 0)
            self.passed.put((conn, request, threading.current_thread()))
            passed = True
            with self.lock:
                if not self.closed:
                    try:
                        os.write(self.wake_w, b"\0")
                    except OSError:  # the pipe is full: the main thread is awake already
                        pass
        except BaseException:  # garbage, a wrong key, a timeout, the connection's end, ...
            pass
        finally:
            with self.lock:
                self.pending.pop(sock, None)
            sock.close()
            if conn is not None and not passed:
                conn.close()

    def close(self) -> None:
        """Stop listening; end the connections being greeted or waiting for their turn."""
        self.sock.close()
        with self.lock:
            self.closed = True
            os.close(self.wake_r)
            os.close(self.wake_w)
            for sock in self.pending:
                try:
                    sock.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
        while True:
            try:
                conn, _, _ = self.passed.get_nowait()
            except queue.Empty:
                break
            conn.close()
