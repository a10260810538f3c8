"""Keep what native libraries print off stdout.

pinocchio, coal and urdfdom write to the C-level standard output (``std::cout``, ``printf``)
while they parse a URDF or load its meshes, e.g. ``Caught: Mesh ... could not be found.``.
stdout is for tables and ``--json`` only, so every call that builds a model or a geometry
model from files runs inside :func:`native_stdout`: file descriptor 1 is pointed at a
temporary file for the call (Python's ``sys.stdout`` and the C stdio buffers flushed first and
last), then restored; what was written is logged at debug level (``-vv``, on stderr) and kept
in :attr:`NativeOutput.text`.

Descriptor 1 belongs to the whole process: the captures are serialised by one lock (nested
captures are fine), and another thread's output to stdout during one is captured with it.
"""

from __future__ import annotations

import contextlib
import ctypes
import logging
import os
import sys
import tempfile
import threading
from dataclasses import dataclass
from typing import Iterator

log = logging.getLogger("wrenchplan")
_LOCK = threading.RLock()


@dataclass
class NativeOutput:
    """What a native library wrote to stdout during a :func:`native_stdout` block."""

    text: str = ""


def _flush_all() -> None:
    """Flush Python's ``sys.stdout`` and every C stdio stream (``fflush(NULL)``)."""
    for stream in (sys.stdout, sys.__stdout__):
        try:
            stream.flush()
        except (AttributeError, ValueError, OSError):  # closed or absent
            pass
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):  # pragma: no cover - no C library handle (not POSIX)
        pass


@contextlib.contextmanager
def native_stdout(label: str = "pinocchio") -> Iterator[NativeOutput]:
    """Capture descriptor 1 for the block; ``label`` names the library in the debug line."""
    out = NativeOutput()
    with _LOCK:
        _flush_all()
        try:
            saved = os.dup(1)
        except OSError:  # no descriptor 1 (closed): nothing can reach stdout anyway
            saved = None
        try:
            sink = tempfile.TemporaryFile() if saved is not None else None
        except OSError:  # no temporary file (full or read-only): run uncaptured
            sink = None
        if sink is None:
            if saved is not None:
                os.close(saved)
            yield out
            return
        try:
            os.dup2(sink.fileno(), 1)
            try:
                yield out
            finally:
                _flush_all()
                os.dup2(saved, 1)
                sink.seek(0)
                out.text = sink.read().decode("utf-8", errors="replace")
        finally:
            os.close(saved)
            sink.close()
    if out.text.strip():
        log.debug("%s printed: %s", label, " | ".join(ln for ln in out.text.strip().splitlines() if ln.strip()))
