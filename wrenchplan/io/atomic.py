"""Atomic outputs: write to a temporary sibling, move into place at the end.

Folders and files get the permissions an ordinary ``mkdir``/``open`` would give under the
process's umask (``tempfile`` alone would make them private, 0700/0600).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Iterator, List, Mapping, Sequence

from ..errors import InputError, OutputExists
from .ownership import check_owned, check_removable, mark, record
from .replace_file import _umask, atomic_file, write_text_atomic  # noqa: F401 (re-exported)


#: the final paths moved into place during the current command (the CLI's Ctrl-C message
#: says what was and was not written); reset by :func:`begin_command`
WRITTEN: List[Path] = []
#: the folder every default output lies directly inside (ignored by ``.gitignore``; README
#: "Where outputs go"), never replaced itself
DEFAULT_ROOT = "reports"
#: the default output roots, never replaced themselves
DEFAULT_ROOTS = (DEFAULT_ROOT,)
#: the default output folder of each command that writes one, under :data:`DEFAULT_ROOT`
#: (``{name}``: the task's, scenario's or robot spec's ``name:``, a label)
DEFAULT_FOLDERS = {"solve": "{name}", "robot": "robot_{name}", "simulate": "sim_{name}", "modes": "modes_{name}"}


def begin_command() -> None:
    WRITTEN.clear()


def resolve_out(final) -> Path:
    """The real path an output will have: absolute, ``..`` taken against the real parent chain
    (links followed), so that the existence check and the final rename see the same folder
    (``a/missing/../existing`` is ``a/existing``)."""
    text = os.fspath(final)
    if not text.strip():
        raise InputError("not a folder name an output can be written to", "''", "--out")
    return Path(os.path.realpath(os.path.abspath(text)))


def default_out(root: str, name: str) -> Path:
    """``root/name``, the default output of a named task, scenario or robot: ``name`` is a
    label (one path component, :data:`~wrenchplan.io.schema.LABEL_RULE`), so the folder lies
    directly inside ``root``."""
    from .schema import LABEL_RULE, is_label

    if not is_label(name, limit=100):  # a label, perhaps with a prefix (robot_<name>)
        raise InputError(f"{name!r} is not a valid name for an output folder: use {LABEL_RULE}", None, "name")
    path = Path(root) / name
    if resolve_out(path).parent != resolve_out(root):
        raise InputError(f"the default output {path} would not lie inside {root}/; name an --out", None, "name")
    return path


def default_output(command: str, name: str) -> Path:
    """The default output folder of ``command`` (:data:`DEFAULT_FOLDERS`) for the label
    ``name``: ``reports/<name>`` for ``solve``, ``reports/sim_<name>`` for ``simulate``, ...
    (:func:`default_out`: it lies directly inside ``reports/``)."""
    if command not in DEFAULT_FOLDERS:
        raise InputError(f"no default output for the command {command!r}", None, "command", sorted(DEFAULT_FOLDERS))
    return default_out(DEFAULT_ROOT, DEFAULT_FOLDERS[command].format(name=name))


def check_replaceable(final: Path) -> None:
    """Refuse an output folder that replacing would destroy more than the output: an empty
    path, the current folder or a folder holding it, the file-system root, a default output
    root (``reports/``) itself."""
    text = os.fspath(final)
    if not text.strip() or not Path(text).name:
        raise InputError("not a folder name an output can be written to", text or "''", "--out")
    here, target = Path.cwd().resolve(), resolve_out(final)
    if target == Path(target.anchor) or here == target or target in here.parents:
        raise InputError("refusing to write (and, with --overwrite, replace) the current folder or a "
                         "folder that holds it; name a subfolder", final, "--out")
    if any(target == here / root for root in DEFAULT_ROOTS):
        raise InputError("refusing to write into the default output folder itself (it holds other outputs); "
                         "name a subfolder", final, "--out")


def check_writable(final: Path, overwrite: bool, what: str = "output", layout: Sequence[str] = ()) -> None:
    """Refuse an existing output unless ``overwrite``, and then unless wrenchplan wrote all of
    it (:func:`~wrenchplan.io.ownership.check_owned`) and it can be removed; refuse an output
    whose replacement would remove the current folder (before any work is done)."""
    check_replaceable(final)
    target = resolve_out(final)
    if os.path.lexists(target):
        if not overwrite:
            raise OutputExists(what, final)
        check_owned(target, what, layout=layout)
        check_removable(target)


@contextlib.contextmanager
def atomic_output_dir(final: Path, overwrite: bool = False, kind: str = "output") -> Iterator[Path]:
    """Yield a temporary directory that replaces ``final`` only if the block succeeds.

    On any exception, ``KeyboardInterrupt`` included, the temporary directory is removed
    and ``final`` is left as it was. The folder gets mode ``0777 & ~umask`` and the marker of
    a wrenchplan output (:func:`~wrenchplan.io.ownership.mark`, of ``kind``) listing what it holds;
    an existing ``final`` is replaced only with ``overwrite`` and only if wrenchplan wrote it.
    """
    shown = Path(final)
    check_writable(shown, overwrite)
    final = resolve_out(shown)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.tmp-", dir=final.parent))
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        mark(tmp, kind)
        if os.path.lexists(final):
            check_writable(shown, overwrite)  # again: the folder may have changed meanwhile
            old = final.with_name(f".{final.name}.old-{os.getpid()}")
            os.replace(final, old)
            os.replace(tmp, final)
            _remove_old(old, final)
        else:
            os.replace(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    WRITTEN.append(shown)


def _remove_old(old: Path, final: Path) -> None:
    """Remove the replaced output; if that fails (its permissions changed after the check),
    say where its remains are rather than leave them silently."""
    errors: List[str] = []
    if sys.version_info >= (3, 12):
        shutil.rmtree(old, onexc=lambda fn, path, exc: errors.append(f"{path}: {exc}"))
    else:
        shutil.rmtree(old, onerror=lambda fn, path, info: errors.append(f"{path}: {info[1]}"))
    if errors:
        WRITTEN.append(final)
        raise InputError(f"the new output is in place, but the old one could not be fully removed: its remains "
                         f"are in {old} ({errors[0]}); remove them yourself", final, "--out")


def write_files_atomic(folder: Path, files: Mapping[str, bytes], replace: tuple = ()) -> None:
    """Add ``files`` (``{relative path: bytes}``) to the existing ``folder`` all or nothing.

    Everything is first written into a temporary sibling folder; only when that succeeded
    are the top-level entries moved into ``folder`` (the entries named in ``replace`` are
    removed first, e.g. an old ``figures/``) and recorded in its marker. An entry that
    exists already is replaced only if wrenchplan wrote it (else :class:`InputError`,
    nothing changed). An error leaves ``folder`` as it was.
    """
    folder = resolve_out(folder)
    tops = {Path(rel).parts[0] for rel in files}
    clash = sorted(n for n in tops | set(replace) if os.path.lexists(folder / n))
    if clash:
        check_owned(folder, "the folder's " + ", ".join(clash), top=clash)
    stage = Path(tempfile.mkdtemp(prefix=".wrenchplan-stage-", dir=folder))
    try:
        os.chmod(stage, 0o777 & ~_umask())
        for rel, data in files.items():
            path = stage / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        for name in sorted(set(replace) | {e.name for e in stage.iterdir() if e.is_dir()}):
            target = folder / name  # owned (checked above); os.replace cannot replace a folder
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            elif name in replace and os.path.lexists(target):
                target.unlink()
        for entry in sorted(stage.iterdir()):
            os.replace(entry, folder / entry.name)
        record(folder, tops)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
