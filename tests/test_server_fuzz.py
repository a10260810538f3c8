"""``wrenchplan serve`` against what no client of it sends (issue 20): garbage, truncated
frames, requests of wrong types after a valid handshake, silent and half-open connections.
None of them stops the server or delays a normal client: after every few cases the server
process is alive and serves a cheap command (``robot --help``) through the real client
(:func:`wrenchplan.cli.client.delegate`) within 1 s. Seeded, bounded, loopback (Unix socket) only.
"""

from __future__ import annotations

import os
import pickle
import random
import signal
import socket
import struct
import subprocess
import time
from collections import OrderedDict
from contextlib import contextmanager
from multiprocessing import AuthenticationError
from multiprocessing.connection import Connection, answer_challenge, deliver_challenge
from pathlib import Path

import pytest

from test_server import start_server
from wrenchplan.cli.client import KEY, SOCKET, delegate, fingerprint

SEED = 20  # issue 20
FAST_S = 1.0  # a normal client is served within this, whatever came before
CLOSED_S = 15.0  # the server's timeouts are 5 s (handshake) + 5 s (request frame)


class Server:
    def __init__(self, folder: Path, proc: subprocess.Popen) -> None:
        self.folder, self.proc, self.key = folder, proc, (folder / KEY).read_bytes()
        self.fp = fingerprint()  # once: files edited later must not make this client stale
        self.env = dict(os.environ, WRENCHPLAN_SERVER=str(folder))

    def request(self, **change) -> dict:
        return dict({"argv": ["robot", "--help"], "cwd": os.getcwd(), "env": dict(os.environ), "umask": 0o022,
                     "fingerprint": self.fp}, **change)


@pytest.fixture(scope="module")
def srv(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fuzz") / "s"
    proc = start_server(folder)
    yield Server(folder, proc)
    if proc.poll() is None and (folder / SOCKET).exists():
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    else:  # a test failed on its death already
        proc.kill()
        proc.wait()
    assert not (folder / SOCKET).exists()


def _ring(signum, frame):
    raise TimeoutError("no answer from the server")


@contextmanager
def _alarm(seconds: float):
    """A TimeoutError in this (main) thread after ``seconds``: a hung server fails the test."""
    previous = signal.signal(signal.SIGALRM, _ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def alive(srv: Server, why: str = "", wait: float = 0.0) -> None:
    time.sleep(wait)  # a dying server takes a moment to go
    if srv.proc.poll() is not None or not (srv.folder / SOCKET).exists():
        srv.proc.kill()
        pytest.fail(f"the server died {why}:\n{srv.proc.stderr.read()}")


def served(srv: Server, capsys, why: str = "") -> None:
    """The server process is alive and a normal client is served (not run here) within 1 s."""
    alive(srv, why)
    capsys.readouterr()
    start = time.monotonic()
    with _alarm(5.0):
        code = delegate(["robot", "--help"], environ=srv.env, fp=srv.fp)
    elapsed = time.monotonic() - start
    out, err = capsys.readouterr()
    assert code == 0 and "Usage:" in out and err == "", f"not served {why}: {code!r} {err!r}"
    assert elapsed < FAST_S, f"served after {elapsed:.2f} s {why}"


def _timeouts(sock: socket.socket, seconds: float) -> None:
    tv = struct.pack("ll", int(seconds), int((seconds % 1) * 1e6))
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO, tv)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDTIMEO, tv)


def raw(srv: Server) -> socket.socket:
    """A connected socket, blocking, every read and write bounded by 5 s."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    _timeouts(sock, 5.0)
    try:
        sock.connect(str(srv.folder / SOCKET))
    except OSError as exc:  # the server is gone, or its backlog is full: it accepts nobody
        sock.close()
        alive(srv, "before this connection", 0.5)
        pytest.fail(f"the server accepted no connection within 5 s ({exc!r})")
    return sock


def challenge(srv: Server, sock: socket.socket) -> None:
    """Read the server's challenge, the first thing it sends."""
    try:
        assert sock.recv(4096)
    except (OSError, AssertionError):
        alive(srv, "before its challenge")
        pytest.fail("the server sent no challenge within 5 s")


def authed(srv: Server, key=None):
    """A socket and its Connection past the key handshake (the client's half of it)."""
    sock = raw(srv)
    conn = Connection(os.dup(sock.fileno()))
    try:
        answer_challenge(conn, key or srv.key)
        deliver_challenge(conn, key or srv.key)
    except (OSError, EOFError):
        conn.close()
        sock.close()
        alive(srv, "in a key handshake", 0.5)
        raise
    return sock, conn


def closed(sock: socket.socket, within: float) -> bool:
    """True when the server ends the connection within ``within`` s (what it sends is read)."""
    deadline = time.monotonic() + within
    try:
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            _timeouts(sock, max(left, 0.01))
            if not sock.recv(65536):
                return True
    except (BlockingIOError, TimeoutError):
        return False
    except ConnectionError:
        return True


def frame(body: bytes) -> bytes:
    return struct.pack("!i", len(body)) + body


def reply(srv: Server, conn: Connection, within: float = 5.0):
    try:
        assert conn.poll(within)
        return conn.recv()
    except (OSError, EOFError, AssertionError):
        alive(srv, "instead of replying", 0.5)
        pytest.fail("the server closed the connection without a reply, or sent none within 5 s")


def _garbage(rng: random.Random) -> bytes:
    kind = rng.randrange(5)
    body = rng.randbytes(rng.randrange(0, 600))
    if kind == 0:  # anything
        return body
    if kind == 1:  # a well-formed frame of anything (a wrong digest, at best)
        return frame(body[:300])
    if kind == 2:  # a frame header claiming more (or less) than follows
        return struct.pack("!i", rng.choice([rng.randrange(1 << 31), -rng.randrange(1 << 31), 257, 0])) + body
    if kind == 3:  # the long form of a header: -1, then 8 bytes of length
        return struct.pack("!iQ", -1, rng.randrange(1 << 64)) + body
    return body[:rng.randrange(1, 4)]  # part of a header


def test_random_bytes_in_the_handshake(srv, capsys):
    rng = random.Random(SEED)
    for case in range(300):
        sock = raw(srv)
        with sock:
            if rng.random() < 0.5:
                challenge(srv, sock)  # first
            try:
                sock.sendall(_garbage(rng))
                sock.shutdown(socket.SHUT_WR)
            except OSError:  # the server hung up already (e.g. on a header it refused)
                pass
            assert closed(sock, 5.0), f"case {case}: the connection stayed open"
        if case % 5 == 4:
            served(srv, capsys, f"after random case {case}")
    served(srv, capsys, "after the random bytes")


def test_truncated_frames(srv, capsys):
    whole = pickle.dumps(srv.request())
    for cut in (1, 2, 3, 4, 5, 50, 255):  # before the key handshake: part of a digest's frame
        with raw(srv) as sock:
            challenge(srv, sock)
            sock.sendall(frame(bytes(300))[:cut])
            sock.shutdown(socket.SHUT_WR)
            assert closed(sock, 5.0)
    served(srv, capsys, "after truncated handshake frames")
    for cut in (1, 3, 4, 10, len(whole) // 2, len(whole) + 3):  # after it: part of the request's frame
        sock, conn = authed(srv)
        with sock, conn:
            sock.sendall(frame(whole)[:cut])
            sock.shutdown(socket.SHUT_WR)
            assert closed(sock, 5.0)
    served(srv, capsys, "after truncated request frames")
    for cut in (1, 2, 10, len(whole) // 2, len(whole) - 1):  # a whole frame of a cut pickle
        sock, conn = authed(srv)
        with sock, conn:
            conn.send_bytes(whole[:cut])
            kind, why = reply(srv, conn)
            assert kind == "refused" and "malformed request" in why, (kind, why)
            assert closed(sock, 5.0)
    served(srv, capsys, "after cut pickles")


def _nested(depth: int) -> bytes:
    return b"\x80\x02" + b"]" * depth + b"a" * (depth - 1) + b"."


def _wrong_requests(srv: Server):
    """(what, frame body) of requests a server must refuse after a valid key handshake."""
    for obj in (None, 0, 1.5, "solve", b"solve", [], ["robot", "--help"], ("robot",), {1, 2}, True):
        yield f"a {type(obj).__name__}", pickle.dumps(obj)
    ok = srv.request()
    for key in ok:
        yield f"no {key}", pickle.dumps({k: v for k, v in ok.items() if k != key})
    bad = {"argv": ["robot --help", [1], ["robot", None], [b"robot"], ["a\0b"], ["\ud800"], ("robot",), None],
           "cwd": [5, "relative", "/nonexistent/folder", "/etc/passwd", "/tmp\0x", b"/tmp", None],
           "env": [[], {1: "x"}, {"A": 1}, {"": "x"}, {"A=B": "x"}, {"A": "x\0y"}, {"A\0": "x"}, "A=B"],
           "umask": ["022", -1, 0o1000, 2 ** 80, True, 1.5, None],
           "fingerprint": [None, 5, b"x"]}
    for key, values in bad.items():
        for value in values:
            yield f"{key}={value!r}", pickle.dumps(dict(ok, **{key: value}))
    yield "an unknown key", pickle.dumps(dict(ok, extra=1))
    yield "an empty dict", pickle.dumps({})
    yield "a class looked up", pickle.dumps(OrderedDict(ok))
    yield "a function looked up", pickle.dumps(os.getcwd)
    yield "a list 100000 deep", _nested(100_000)
    yield "an empty frame", b""
    rng = random.Random(SEED + 1)
    for i in range(60):
        yield f"random frame {i}", rng.randbytes(rng.randrange(1, 400))


def test_wrong_requests_after_a_valid_handshake(srv, capsys):
    cases = list(_wrong_requests(srv))
    assert len(cases) > 100
    for i, (what, body) in enumerate(cases):
        sock, conn = authed(srv)
        with sock, conn:
            conn.send_bytes(body)
            kind, why = reply(srv, conn)
            assert kind == "refused" and "malformed request" in why, (what, kind, why)
            assert closed(sock, 5.0), what
        if i % 5 == 4:
            served(srv, capsys, f"after {what}")
    sock, conn = authed(srv)  # a client of other code is told so, as before
    with sock, conn:
        conn.send(srv.request(fingerprint="other code", argv="not even a list"))
        assert reply(srv, conn)[0] == "stale"
    sock, conn = authed(srv)  # a frame over the request's limit: hung up on, no reply
    with sock, conn:
        sock.sendall(struct.pack("!i", (1 << 31) - 1) + bytes(1000))
        assert closed(sock, 5.0)
    served(srv, capsys, "after the wrong requests")


def test_a_wrong_key_and_garbage_while_a_request_runs(srv, capsys):
    with pytest.raises(AuthenticationError):
        authed(srv, key=b"not the key")
    served(srv, capsys, "after a wrong key")
    said = {"garbage": frame(b"garbage"), "a function": frame(pickle.dumps(os.getcwd)),
            "a frame over the limit": struct.pack("!i", (1 << 31) - 1) + bytes(100)}
    for what, data in said.items():
        sock, conn = authed(srv)  # a valid request, then garbage on its interrupt channel
        with sock, conn:
            conn.send(srv.request())
            sock.sendall(data)
            assert reply(srv, conn)[0] == "ready", what
            messages = [reply(srv, conn)]
            while messages[-1][0] != "exit" and len(messages) < 100:
                messages.append(reply(srv, conn))
            assert messages[-1] == ("exit", 130), (what, messages)  # stopped as by Ctrl-C, nothing ran
        served(srv, capsys, f"after {what} while a request ran")


def test_a_silent_connection_does_not_block_a_normal_client(srv, capsys):
    with raw(srv):  # connected, says nothing, stays
        served(srv, capsys, "while a silent connection is open")
        served(srv, capsys, "while a silent connection is open (twice)")


def test_silent_and_half_open_connections(srv, capsys):
    silent = [raw(srv) for _ in range(5)]  # say nothing
    listening = raw(srv)
    challenge(srv, listening)  # read, answer nothing
    after_key, conn = authed(srv)  # pass the key handshake, send no request
    half = raw(srv)
    challenge(srv, half)
    half.sendall(frame(bytes(20))[:10])  # half a frame, then nothing
    held = silent + [listening, after_key, half]
    try:
        served(srv, capsys, "while 8 silent connections are open")
        start = time.monotonic()
        for sock in held:  # the server's timeouts end them all
            assert closed(sock, CLOSED_S - (time.monotonic() - start)), "a silent connection was never closed"
    finally:
        conn.close()
        for sock in held:
            sock.close()
    served(srv, capsys, "after the silent connections")
    whole = pickle.dumps(srv.request())
    for stage in ("at once", "after the challenge", "mid-digest", "after the key", "mid-request"):
        if stage in ("after the key", "mid-request"):
            sock, conn = authed(srv)
            conn.close()
            part = frame(whole)[:len(whole) // 2] if stage == "mid-request" else b""
        else:
            sock = raw(srv)
            if stage != "at once":
                challenge(srv, sock)
            part = frame(bytes(16))[:9] if stage == "mid-digest" else b""
        with sock:
            sock.sendall(part)
            sock.shutdown(socket.SHUT_WR)  # half-open: the server reads its end
            assert closed(sock, 2.0), stage
        served(srv, capsys, f"after a connection half-closed {stage}")
    for _ in range(20):  # connect and go at once
        raw(srv).close()
    served(srv, capsys, "after connections that went at once")
