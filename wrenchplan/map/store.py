"""A map folder on disk: the grid manifest and one small JSON file per finished point.

Layout of ``--out DIR``::

    DIR/grid.json          what the map is of (hashes of the task text, the robot spec and the
                           URDF the model is built from; the axes): resume guard
    DIR/points/<i>.json    the result of grid point i (flat C-order index), written
                           atomically as soon as it completes
    DIR/plans/<i>/         a full results folder per point (``--keep-plans``)
    DIR/map.nc             the xarray Dataset (NetCDF), written at the end (partial=1 after Ctrl-C)
    DIR/map.png            heat map of the margin and binding-constraint map

Rerunning the same command on the same ``DIR`` skips the points already in ``points/``;
a different task or grid is refused (``--overwrite`` starts afresh).
"""

from __future__ import annotations

import hashlib
import json
import logging
import shutil
from pathlib import Path
from typing import Optional

from ..errors import InputError
from ..io.atomic import check_replaceable, check_writable, resolve_out, write_text_atomic
from ..io.ownership import mark
from ..io.results import dumps
from ..verdict import FEASIBLE, INFEASIBLE, POINT_STATUSES

log = logging.getLogger("wrenchplan")
FORMAT = "wrenchplan-map/1"
MANIFEST = "grid.json"
#: what a map folder holds (glob patterns of its entries; leftovers of an interrupted atomic write
#: start with a dot): the folder's ownership marker names them, and a map folder written before
#: markers existed is recognised by them
LAYOUT = ("grid.json", ".grid.json.*", "points", "points/*.json", "points/.*", "plans", "plans/*",
          "map.nc", ".map.nc.*", "map.png", ".map.png.*", "report.html", "report.md", "scene.glb", "figures",
          "figures/*", ".wrenchplan-stage-*")


def sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def model_sha256(model) -> str:
    """The hash of what a :class:`~wrenchplan.model.RobotModel` is built from beyond its spec
    file: the URDF text (composed by wrenchplan or read from the file it names, e.g. an
    example-robot-data or mounted robot's) and the link pairs left out of the collision check."""
    pairs = sorted(tuple(p) for p in model.spec.disabled_pairs)
    return sha256(model.urdf_text + "\n" + json.dumps(pairs))


#: the manifest keys a resumed map must share with the folder's, and their names in messages
_IDENTITY = {"format": "format", "task_sha256": "task file", "robot_sha256": "robot spec",
             "model_sha256": "robot model (URDF)", "grid": "grid", "warm_start": "warm-start setting"}


def manifest(task_file: Path, task_text: str, robot_file: Path, robot_text: str, model_digest: str, grid,
             warm: bool) -> dict:
    """What identifies a map: the task (by content), the robot spec and its model (by content,
    :func:`model_sha256`) and the grid axes."""
    return {"format": FORMAT, "task_file": str(task_file), "task_sha256": sha256(task_text),
            "robot_file": str(robot_file), "robot_sha256": sha256(robot_text), "model_sha256": model_digest,
            "grid": grid.to_dict(), "warm_start": bool(warm)}


def _same(old: dict, new: dict) -> list:
    """The names of what differs; a manifest written before ``model_sha256`` existed (wrenchplan
    0.2.0 before 17 Dec 2026) is not compared on it (:meth:`MapStore.open` warns)."""
    keys = [k for k in _IDENTITY if k in old or k != "model_sha256"]
    return [_IDENTITY[k] for k in keys if old.get(k) != new.get(k)]


def _number(x, none: bool = True) -> bool:
    return (none and x is None) or (isinstance(x, (int, float)) and not isinstance(x, bool))


def record_problem(rec, stem: str, grid=None) -> Optional[str]:
    """Why ``rec`` (read from ``points/<stem>.json``) is not a point record of ``grid``'s map,
    or ``None``: the fields that go into ``map.nc`` must have their types."""
    if not isinstance(rec, dict):
        return "not a point record (unreadable or not a JSON object)"
    i = rec.get("index")
    if not _number(i, none=False) or isinstance(i, float) or str(i) != stem:
        return "its index is not its file's number"
    if grid is not None and not 0 <= i < grid.size:
        return f"index {i} is outside this map's {grid.size} points"
    if rec.get("status") not in POINT_STATUSES:
        return f"status {rec.get('status')!r} is not one of {', '.join(POINT_STATUSES)}"
    if rec["status"] in (FEASIBLE, INFEASIBLE) and not _number(rec.get("min_slack"), none=False):
        return "a solved point without a numeric min_slack"
    if not all(_number(rec.get(k)) for k in ("min_slack", "solve_time", "wall_time", "binding_vertex")):
        return "a numeric field is not a number"
    for k in ("q", "K_a_diag", "f_c", "contact_point"):
        v = rec.get(k)
        if v is not None and not (isinstance(v, list) and all(_number(x, none=False) for x in v)):
            return f"{k} is not a list of numbers"
    kinds = rec.get("min_slack_by_kind")
    if kinds is not None and not (isinstance(kinds, dict) and all(_number(v) for v in kinds.values())):
        return "min_slack_by_kind is not a mapping of numbers"
    point = rec.get("point")
    if grid is not None and point is not None:
        want = grid.overrides(i)
        if not isinstance(point, dict) or set(point) != set(want) or not all(
                _number(point[k], none=False) and abs(point[k] - want[k]) <= 1e-9 * max(1.0, abs(want[k])) for k in want):
            return f"it is the point {point} of another grid (this map's point {i} is {want})"
    return None


class MapStore:
    """The per-point results of one map folder."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.created = False
        self._warned: set = set()
        self.points_dir = self.folder / "points"
        self.plans_dir = self.folder / "plans"

    @classmethod
    def open(cls, folder: Path, meta: dict, overwrite: bool = False) -> "MapStore":
        """Create ``folder``, or reopen it to resume the same map; refuse anything else."""
        check_replaceable(folder)  # --out '' or . with --overwrite would remove the current folder
        folder = resolve_out(folder)  # the path checked is the path written
        man = folder / MANIFEST
        if folder.exists() and overwrite:
            check_writable(folder, True, "the map folder", layout=LAYOUT)  # only a folder wrenchplan wrote
            shutil.rmtree(folder)
        elif man.is_file():
            try:
                old = json.loads(man.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = None
            if not isinstance(old, dict):
                raise InputError("unreadable map manifest; overwrite the map to start afresh", man) from None
            diff = _same(old, meta)
            if diff:
                raise InputError("this folder holds a map of a different " + ", ".join(diff)
                                 + "; pass --overwrite to replace it", folder)
            if "model_sha256" not in old:
                log.warning("%s: map written by an earlier wrenchplan: the robot model (URDF) of its finished "
                            "points cannot be checked; resuming on the robot spec's hash alone", man)
        elif folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
            raise InputError("output exists and is not a map folder; a map starts in a new or empty folder, resumes "
                             "its own, or (--overwrite) replaces a folder wrenchplan wrote", folder, "--out")
        store = cls(folder)
        store.created = not folder.exists()  # a new folder: removed again if the map cannot start
        store.points_dir.mkdir(parents=True, exist_ok=True)
        if not man.is_file():
            write_text_atomic(man, dumps(meta))
        mark(folder, "map", LAYOUT, listing=False)  # a resumed folder's other entries stay foreign
        return store

    def done(self, grid=None) -> dict:
        """``{index: record}`` of the points already finished. A file that is not a record of
        this map's grid (unreadable, damaged, another map's, an index outside ``grid``) is
        left out with a warning: the point is solved again."""
        out = {}
        for path in sorted(self.points_dir.glob("*.json")):
            try:
                rec = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                rec = None
            problem = record_problem(rec, path.stem, grid)
            if problem is not None:
                if path not in self._warned:  # once per file (the CLI and run_map both ask)
                    self._warned.add(path)
                    log.warning("%s: %s; the point is solved again", path, problem)
                continue
            out[rec["index"]] = rec
        return out

    def discard_if_new(self) -> None:
        """Remove the folder again when this run created it and no point is in it yet (an
        engine that could not start leaves nothing behind, so a corrected command is not
        refused as another map)."""
        if self.created and not any(self.points_dir.glob("*.json")):
            shutil.rmtree(self.folder, ignore_errors=True)

    def write(self, record: dict) -> None:
        write_text_atomic(self.points_dir / f"{int(record['index'])}.json", dumps(record))
