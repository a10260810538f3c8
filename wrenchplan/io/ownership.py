"""What wrenchplan wrote: the marker of an output folder and the checks ``--overwrite`` makes.

Every output folder wrenchplan writes carries ``.wrenchplan-output.json``: the list of the
entries (files, folders, links; paths relative to the folder) wrenchplan put there, plus, for
a folder that grows after it is written (a map's ``points/``), glob patterns of the entries it
adds later. An existing output is replaced or changed only when every entry below it is in its
marker's list, matches one of its patterns, or lies in a sub-folder that is itself owned (a
plan's ``verify/``): a folder that holds anything else, or has no marker, is never replaced.
A folder without a marker may be recognised by its layout alone (``layout=``, the map folder of
wrenchplan 0.2.0, written before markers existed).
"""

from __future__ import annotations

import fnmatch
import json
import os
from pathlib import Path
from typing import Iterable, List, Optional, Sequence

from ..errors import InputError
from .replace_file import write_text_atomic

MARKER = ".wrenchplan-output.json"
FORMAT = "wrenchplan-output/1"


def _read(folder: Path) -> Optional[dict]:
    path = folder / MARKER
    if path.is_symlink() or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not (isinstance(data, dict) and data.get("format") == FORMAT and isinstance(data.get("entries"), list)
            and isinstance(data.get("patterns", []), list)):
        return None
    return data


def entries(folder: Path) -> List[str]:
    """Every entry below ``folder`` (relative POSIX paths; folders end in ``/``; links are not
    followed), the marker itself left out."""
    out = []
    for root, dirs, files in os.walk(folder, followlinks=False):
        rel = Path(root).relative_to(folder)
        for d in dirs:
            p = rel / d
            out.append(p.as_posix() + ("" if (Path(root) / d).is_symlink() else "/"))
        out.extend((rel / f).as_posix() for f in files)
    return sorted(e for e in out if e != MARKER)


def _write(folder: Path, data: dict) -> None:
    write_text_atomic(folder / MARKER, json.dumps(data, indent=1, sort_keys=True) + "\n")


def mark(folder: Path, kind: str, patterns: Sequence[str] = (), listing: bool = True) -> None:
    """Mark ``folder`` as a wrenchplan output of ``kind`` holding what is in it now (without
    ``listing``: nothing but) what matches ``patterns``, now and later."""
    folder = Path(folder)
    _write(folder, {"format": FORMAT, "kind": kind, "entries": entries(folder) if listing else [],
                    "patterns": list(patterns)})


def record(folder: Path, added: Iterable[str], kind: str = "additions") -> None:
    """Add the entries now below the top-level names ``added`` to ``folder``'s marker (a
    report written into a plan folder); a folder without a marker gets one listing only them,
    so the rest of it stays foreign."""
    folder = Path(folder)
    data = _read(folder) or {"format": FORMAT, "kind": kind, "entries": [], "patterns": []}
    added = set(added)
    new = [e for e in entries(folder) if e.split("/", 1)[0] in added]
    data["entries"] = sorted(set(data["entries"]) | set(new))
    _write(folder, data)


def foreign(folder: Path, top: Optional[Iterable[str]] = None, layout: Sequence[str] = ()) -> List[str]:
    """The entries below ``folder`` (or only below its top-level names ``top``) that wrenchplan
    did not write; ``[MARKER]`` when it carries no marker and ``layout`` (glob patterns) does
    not recognise it."""
    folder = Path(folder)
    data = _read(folder)
    if data is None and not layout:
        return [MARKER]
    listed = set(data["entries"]) if data else set()
    patterns = list(data.get("patterns", [])) if data else list(layout)
    top = None if top is None else set(top)
    owned_dirs: List[str] = []
    bad = []
    for e in entries(folder):
        if top is not None and e.rstrip("/").split("/", 1)[0] not in top:
            continue
        if any(e.startswith(d) for d in owned_dirs):
            continue
        if e in listed or any(fnmatch.fnmatchcase(e.rstrip("/"), p) for p in patterns):
            continue
        if e.endswith("/") and _read(folder / e) is not None:  # a nested output: judged on its own
            inner = foreign(folder / e)
            bad.extend(e + x for x in inner)
            owned_dirs.append(e)
            continue
        bad.append(e)
    return bad


def check_owned(folder: Path, what: str = "output", top: Optional[Iterable[str]] = None,
                layout: Sequence[str] = ()) -> None:
    """Refuse to replace ``folder`` (or its entries ``top``) unless wrenchplan wrote all of it."""
    folder = Path(folder)
    if folder.is_symlink() or not folder.is_dir():
        raise InputError(f"{what} exists and is not a folder wrenchplan wrote (a file or a link); "
                         "wrenchplan replaces only what it wrote: remove it yourself or choose another --out",
                         folder, "--out")
    bad = foreign(folder, top, layout)
    if bad == [MARKER]:
        raise InputError(f"{what} exists and was not written by wrenchplan (no {MARKER} marker); wrenchplan "
                         "replaces only what it wrote: remove it yourself or choose another --out", folder, "--out")
    if bad:
        shown = ", ".join(bad[:3]) + (f" and {len(bad) - 3} more" if len(bad) > 3 else "")
        raise InputError(f"{what} holds entries wrenchplan did not write ({shown}); it is not replaced: move them "
                         "out or choose another --out", folder, "--out")


def check_removable(folder: Path) -> None:
    """Refuse before any work when ``folder`` could not be removed after its replacement
    (a read-only folder or parent): the old output would be left behind half-removed."""
    folder = Path(folder)
    for d in [folder.parent, folder] + [Path(r) / x for r, ds, _ in os.walk(folder) for x in ds
                                          if not (Path(r) / x).is_symlink()]:
        if not os.access(d, os.W_OK | os.X_OK):
            raise InputError(f"cannot replace this output: {d} is not writable, so the old output could not be "
                             "removed; nothing was changed", folder, "--out")
