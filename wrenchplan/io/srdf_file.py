"""Write an automatic collision set-up (:class:`~wrenchplan.collision.setup.CollisionSetup`) as a
file the user can read and declare: an SRDF in MoveIt's format (``<disable_collisions link1
link2 reason="Adjacent|Always|Never"/>``, read back by
:func:`~wrenchplan.io.environment_file.read_srdf_disabled_pairs`) or the YAML of a robot spec's
``collision.disabled_pairs``.

Each file starts with a line that says wrenchplan wrote it. An existing file is replaced only
with ``overwrite`` and only if it starts with that line (never a file wrenchplan did not
write), atomically (:func:`~wrenchplan.io.atomic.write_text_atomic`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from xml.sax.saxutils import quoteattr

from ..errors import InputError, OutputExists
from .atomic import WRITTEN, write_text_atomic

MARK = "written by wrenchplan robot: automatic collision set-up"
SRDF_MARK = f"<!-- {MARK}"
YAML_MARK = f"# {MARK}"


def _percent(x) -> str:
    return f"{100.0 * x:.1f} %"


def _origin(setup, robot: str, spec: str) -> str:
    return (f"{MARK} of {robot} ({spec}): {setup.samples} configurations (seed {setup.seed}) by the fitted "
            f"capsules, margin {1e3 * setup.margin:g} mm; Always = within the margin at the neutral configuration "
            f"and in >= {_percent(setup.always_fraction)} of them, Never = never within it")


def srdf_text(setup, robot: str, spec: str) -> str:
    """The SRDF of the disabled pairs (Adjacent, Always, Never), MoveIt's ``disable_collisions``."""
    origin = _origin(setup, robot, spec).replace("--", "- -")  # "--" may not appear in an XML comment
    lines = ['<?xml version="1.0"?>', f"<!-- {origin} -->", f"<robot name={quoteattr(robot)}>"]
    for p in setup.pairs:
        if not p.disabled:
            continue
        note = "" if p.in_collision is None else f"  <!-- in collision in {_percent(p.in_collision)} -->"
        lines.append(f"  <disable_collisions link1={quoteattr(p.link1)} link2={quoteattr(p.link2)} "
                     f"reason={quoteattr(p.reason)}/>{note}")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def pairs_yaml_text(setup, robot: str, spec: str) -> str:
    """The ``collision: {disabled_pairs: [...]}`` section of a robot spec (Always and Never pairs:
    adjacent links are never checked)."""
    lines = [f"# {_origin(setup, robot, spec)}", "collision:", "  disabled_pairs:"]
    rows = [p for p in setup.pairs if p.disabled and p.in_collision is not None]
    for p in rows:
        lines.append(f"    - [{json.dumps(p.link1)}, {json.dumps(p.link2)}]   # {p.reason}, "
                     f"in collision in {_percent(p.in_collision)}")
    if not rows:
        lines[-1] += " []"
    return "\n".join(lines) + "\n"


def _ours(path: Path, mark: str) -> bool:
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(4096)
    except (OSError, UnicodeDecodeError):
        return False
    lines = head.splitlines()
    return any(ln.startswith(mark) for ln in lines[:2])


def check_generated(path: Path, overwrite: bool, mark: str, option: str) -> None:
    """Refuse to write ``path`` if it exists, unless ``overwrite`` and wrenchplan wrote it (its
    first lines carry ``mark``); a link or a folder is never replaced."""
    path = Path(path)
    if not os.path.lexists(path):
        return
    if not overwrite:
        raise OutputExists(f"the file for {option}", path)
    if path.is_symlink() or not path.is_file() or not _ours(path, mark):
        raise InputError(f"refusing to replace a file wrenchplan did not write (it does not start with "
                         f"'{mark}'); remove it yourself or name another file", path, option)


def write_generated(path: Path, text: str, overwrite: bool, mark: str, option: str) -> None:
    """Write ``text`` to ``path`` atomically, after :func:`check_generated` (again: the file
    may have appeared meanwhile)."""
    path = Path(path)
    check_generated(path, overwrite, mark, option)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, text)
    WRITTEN.append(path)
