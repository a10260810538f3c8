"""The house plan (issue 22): the package's rooms stand on floors, and no import runs back up.

A *room* is a top-level module of ``wrenchplan`` or one of its subpackages (``solve``,
``statics``, ``io``, ...); its imports are those of every module inside it, lazy ones
included (:func:`test_architecture.import_graph`). The rooms form a layered graph without
cycles: each room can be built from the floors below it.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from test_architecture import PKG, import_cycles, import_graph  # noqa: E402

MAX_TOP_LEVEL = 15


def room(module: str) -> str:
    return module.split(".")[0] if module else "wrenchplan"


def room_graph(graph: dict) -> dict:
    """``{room: {imported room: (module, imported module)}}`` without a room's own imports."""
    out = {}
    for mod, targets in graph.items():
        out.setdefault(room(mod), {})
        for t in targets:
            a, b = room(mod), room(t)
            if a != b:
                out[a].setdefault(b, (mod or "wrenchplan", t or "wrenchplan"))
                out.setdefault(b, {})
    return out


def floors(rooms: dict) -> dict:
    """Floor of each room in an acyclic room graph: 0 for a room that imports no other room,
    else one above the highest room it imports."""
    level = {}

    def floor(r, seen=()):
        if r not in level:
            assert r not in seen, f"cycle through {r}"
            level[r] = 1 + max((floor(t, seen + (r,)) for t in rooms[r]), default=-1)
        return level[r]

    for r in rooms:
        floor(r)
    return level


def test_rooms_form_floors_no_import_runs_back_up():
    rooms = room_graph(import_graph())
    cycles = import_cycles({r: dict.fromkeys(t) for r, t in rooms.items()})
    lines = []
    for comp in cycles:
        members = set(comp)
        lines += [f"  {a} -> {b}  ({rooms[a][b][0]} imports {rooms[a][b][1]})"
                  for a in comp for b in sorted(rooms[a]) if b in members]
    assert not cycles, "imports between rooms that run in a circle:\n" + "\n".join(lines)
    level = floors(rooms)
    # the layering the README's "Architecture" section draws
    assert level["errors"] == 0 and level["arrays"] == 0
    assert level["statics"] < level["solve"] < level["api"] < level["cli"]
    assert level["spec"] < level["statics"]
    assert level["io"] < level["api"] and level["map"] < level["api"] and level["report"] < level["api"]
    assert level["model"] < level["io"], "io builds models; the model reads no file"


def test_at_most_fifteen_modules_at_the_top_level():
    top = sorted(p.stem for p in PKG.glob("*.py") if p.name != "__init__.py")
    assert len(top) <= MAX_TOP_LEVEL, top


def test_the_floor_computation_finds_a_planted_cycle():
    """The checker is not blind: a room graph with a back edge has a cycle, a layered one has floors."""
    rooms = {"a": {"b": ("a", "b")}, "b": {"c": ("b", "c")}, "c": {}}
    assert floors(rooms) == {"c": 0, "b": 1, "a": 2}
    rooms["c"]["a"] = ("c.x", "a")
    assert import_cycles({r: dict.fromkeys(t) for r, t in rooms.items()}) == [["a", "b", "c"]]
