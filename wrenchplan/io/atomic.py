"""Atomic outputs: write to a temporary sibling, move into place at the end.

Folders and files get the permissions an ordinary ``mkdir``/``open`` would give under the
process's umask (``tempfile`` alone would make them private, 0700/0600).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator, Mapping

from ..errors import InputError, OutputExists


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_replaceable(final: Path) -> None:
    """Refuse an output folder that replacing would destroy more than the output: an empty
    path, the current folder or a folder holding it, the file-system root."""
    text = str(final)
    if not text.strip() or not Path(text).name:
        raise InputError("not a folder name an output can be written to", text or "''", "--out")
    here, target = Path.cwd().resolve(), Path(final).resolve()
    if target == Path(target.anchor) or here == target or target in here.parents:
        raise InputError("refusing to write (and, with --overwrite, replace) the current folder or a "
                         "folder that holds it; name a subfolder", final, "--out")


def check_writable(final: Path, overwrite: bool) -> None:
    """Refuse an existing output unless ``overwrite``, and an output whose replacement would
    remove the current folder (before any work is done)."""
    check_replaceable(final)
    if final.exists() and not overwrite:
        raise OutputExists("output", final)


@contextlib.contextmanager
def atomic_output_dir(final: Path, overwrite: bool = False) -> Iterator[Path]:
    """Yield a temporary directory that replaces ``final`` only if the block succeeds.

    On any exception, ``KeyboardInterrupt`` included, the temporary directory is removed
    and ``final`` is left as it was. The folder gets mode ``0777 & ~umask``.
    """
    final = Path(final)
    check_writable(final, overwrite)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.tmp-", dir=final.parent))
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        if final.exists():
            old = final.with_name(f".{final.name}.old-{os.getpid()}")
            os.replace(final, old)
            os.replace(tmp, final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def write_files_atomic(folder: Path, files: Mapping[str, bytes], replace: tuple = ()) -> None:
    """Add ``files`` (``{relative path: bytes}``) to the existing ``folder`` all or nothing.

    Everything is first written into a temporary sibling folder; only when that succeeded
    are the top-level entries moved into ``folder`` (the entries named in ``replace`` are
    removed first, e.g. an old ``figures/``). An error leaves ``folder`` as it was.
    """
    folder = Path(folder)
    stage = Path(tempfile.mkdtemp(prefix=".wrenchplan-stage-", dir=folder))
    try:
        os.chmod(stage, 0o777 & ~_umask())
        for rel, data in files.items():
            path = stage / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        for name in replace:
            target = folder / name
            if target.is_dir():
                shutil.rmtree(target)
            elif target.exists():
                target.unlink()
        for entry in sorted(stage.iterdir()):
            os.replace(entry, folder / entry.name)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextlib.contextmanager
def atomic_file(path: Path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary sibling path of ``path``; when the block succeeds it replaces ``path``
    (mode ``0666 & ~umask``), on any exception it is removed and ``path`` is left as it was."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    """Write a text file through a temporary sibling and ``os.replace``."""
    with atomic_file(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
