"""Read a robot spec YAML (``robots/*.yaml``) into a :class:`~wrenchplan.spec.robot_spec.RobotSpec`.

A spec names one URDF (``urdf:``, a path relative to the spec file or
``example-robot-data:<path under its robots/ folder>``), or composes one: an elastic ``base:``
chain with robot URDFs mounted on it, extra ``frames:``, ``locked_joints:``. A composed model
carries its URDF text (``RobotSpec.urdf_text``), also written to a cache file (``urdf``) so a
plan can name a file that loads exactly the planned model.
"""

from __future__ import annotations

import fnmatch
import hashlib
import importlib.metadata
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

from ..errors import InputError
from ..robot_build.locked import expand_patterns, lock_joints, movable_joints
from ..robot_build.urdf_compose import ComposeError, compose_urdf
from ..spec.robot_spec import RobotSpec
from .atomic import write_text_atomic
from .base_file import read_base, read_frames
from .environment_file import collision_disabled_pairs, spec_collision_keys
from ..native import native_stdout
from .schema import Section, load_mapping

KEYS = ("name", "urdf", "package_dirs", "flexible_joints", "K_f", "B_f", "actuated_joints",
        "support_frame", "task_frame", "torque_limits", "position_limits", "K_a_bounds",
        "base", "frames", "locked_joints", "collision")
ERD = "example-robot-data:"


def example_robot_data_share() -> Path:
    """``<site-packages>/cmeel.prefix/share`` of the installed example-robot-data."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise InputError("package 'example-robot-data' is not installed") from None
    return Path(str(dist.locate_file("cmeel.prefix/share")))


def resolve_urdf(sec: Section, key: str, spec_dir: Path) -> Path:
    """The URDF file named by ``sec[key]``: ``example-robot-data:<path>`` or relative path."""
    ref = sec.string(key)
    if ref.startswith(ERD):
        robots = example_robot_data_share() / "example-robot-data" / "robots"
        path = robots / ref[len(ERD):]
        if not path.is_file():
            first = Path(ref[len(ERD):]).parts[:1]
            if first and (robots / first[0]).is_dir():
                choices = sorted(str(p.relative_to(robots)) for p in (robots / first[0]).rglob("*.urdf"))
            else:
                choices = sorted(p.name for p in robots.iterdir() if p.is_dir())
            raise sec.error(key, f"no file '{ref[len(ERD):]}' in example-robot-data ({robots})", choices)
        return path
    path = (spec_dir / ref).resolve()
    if not path.is_file():
        raise sec.error(key, f"URDF file not found: {path}")
    return path


def mesh_search_dirs(package_dirs: Sequence[Path]) -> List[Path]:
    """The folders pinocchio looks a ``package://`` or relative mesh path up in: the package
    folders, then ``$ROS_PACKAGE_PATH`` and ``$AMENT_PREFIX_PATH/share`` (its ``rosPaths``)."""
    dirs = [Path(d) for d in package_dirs]
    dirs += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    dirs += [Path(d) / "share" for d in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if d]
    return dirs


def mesh_file(uri: str, dirs: Sequence[Path]) -> Optional[Path]:
    """The file pinocchio loads for the mesh ``uri`` (its ``retrieveResourcePath``), ``None`` if
    there is none: ``package://`` and ``model://`` under ``dirs``, ``file://`` and absolute
    paths as given, a relative path under ``dirs`` (not beside the URDF)."""
    if "://" in uri:
        scheme, rest = uri.split("://", 1)
        if scheme in ("package", "model"):
            candidates = [d / rest for d in dirs]
        elif scheme == "file":
            candidates = [Path(rest)]
        else:
            raise ValueError(f"pinocchio handles no '{scheme}://' mesh paths (package://, file:// or a path)")
    elif Path(uri).is_absolute():
        candidates = [Path(uri)]
    else:
        candidates = [d / uri for d in dirs] if uri else []
    return next((c for c in candidates if c.is_file()), None)


def urdf_meshes(urdf_text: str) -> List[tuple]:
    """``(uri, key)`` of every ``<mesh>`` of the URDF's links, ``key`` naming its element
    (``link[l3].collision.mesh``, ``link[l3].visual[1].mesh`` for a second visual)."""
    out = []
    for link in ET.fromstring(urdf_text).iter("link"):
        for kind in ("visual", "collision"):
            elements = link.findall(kind)
            for i, el in enumerate(elements):
                for mesh in el.iter("mesh"):
                    index = f"[{i}]" if len(elements) > 1 else ""
                    out.append((mesh.get("filename", ""), f"link[{link.get('name', '?')}].{kind}{index}.mesh"))
    return out


def check_meshes(sec: Section, urdf_path: Path, urdf_text: str, package_dirs: Sequence[Path]) -> None:
    """Every mesh file of the URDF exists, before pinocchio is asked to load it (it prints and
    goes on, or fails with a message naming no file). A missing ``package://`` mesh is a fault
    of the spec's ``package_dirs``; any other names the URDF and the link's element."""
    dirs = mesh_search_dirs(package_dirs)
    packaged = []
    for uri, key in urdf_meshes(urdf_text):
        try:
            found = mesh_file(uri, dirs)
        except ValueError as exc:
            raise InputError(f"mesh '{uri}': {exc}", urdf_path, key) from None
        if found is not None:
            continue
        if uri.startswith(("package://", "model://")):
            packaged.append((uri, key))
            continue
        if not uri:
            raise InputError("the mesh has no filename", urdf_path, key)
        if uri.startswith("file://") or Path(uri).is_absolute():
            where = Path(uri[len("file://"):] if uri.startswith("file://") else uri)
            raise InputError(f"mesh file not found: {where}", urdf_path, key)
        hint = ""
        if (urdf_path.parent / uri).is_file():
            hint = f"; it is beside the URDF: add '{urdf_path.parent}' to package_dirs of {sec.file}"
        raise InputError(f"mesh file '{uri}' not found: a relative mesh path is looked up in the package "
                         f"folders, and none has it (package_dirs of {sec.file}: {[str(d) for d in package_dirs]})"
                         + hint, urdf_path, key)
    if packaged:
        uri, key = packaged[0]
        raise sec.error("package_dirs", f"{len(packaged)} package:// mesh paths of {urdf_path} are found in no "
                        f"package folder, e.g. {uri} ({key}) (folders: {[str(p) for p in package_dirs]})")


def cache_urdf(name: str, text: str) -> Path:
    """Write a composed URDF to ``$XDG_CACHE_HOME/wrenchplan/robots/<name>-<sha256>.urdf``."""
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "wrenchplan" / "robots"
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", name)
    path = root / f"{safe}-{hashlib.sha256(text.encode()).hexdigest()[:16]}.urdf"
    try:
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            root.mkdir(parents=True, exist_ok=True)
            write_text_atomic(path, text)
    except OSError:  # no writable cache: the system's temporary folder
        path = Path(tempfile.gettempdir()) / "wrenchplan-robots" / path.name
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, text)
    return path


def _matrix(sec: Section, name: str, n: int) -> np.ndarray:
    """``n`` diagonal values or an ``n x n`` matrix."""
    if n == 0 and not sec.has(name):
        return np.zeros((0, 0))
    arr = sec.array(name)
    if arr.shape == (n,):
        return np.diag(arr)
    if arr.shape == (n, n):
        return arr
    raise sec.error(name, f"must be {n} diagonal values or a {n}x{n} matrix, got shape {arr.shape}")


def _limits(sec: Section, name: str) -> dict:
    out = {}
    table = sec.section(name, {})
    for joint in table.data:
        pair = table.array(str(joint), (2,))
        out[str(joint)] = (float(pair[0]), float(pair[1]))
    return out


def _block_diag(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((len(a) + len(b),) * 2)
    out[: len(a), : len(a)], out[len(a):, len(a):] = a, b
    return out


def _compose(sec: Section, path: Path, pkgs: list):
    """``(urdf path or None, urdf text or None, base, locked)`` for the spec's model."""
    used_erd = []
    sources = {}  # URDF file -> its text, for the mesh check

    def load(s: Section, key: str) -> str:
        p = resolve_urdf(s, key, path.parent)
        used_erd.append(s.string(key).startswith(ERD))
        try:
            text = p.read_text(encoding="utf-8")
            ET.fromstring(text)
        except (OSError, ET.ParseError) as exc:
            raise s.error(key, f"cannot read the URDF {p}: {exc}") from None
        sources.setdefault(p, text)
        return text

    base = mounts = None
    if sec.has("base"):
        if sec.has("urdf"):
            raise sec.error("urdf", "with 'base:', the robots are given by base.mounts[*].urdf")
        base, mounts = read_base(sec.section("base"), load)
        urdf_file, text = None, None
    else:
        text = load(sec, "urdf")
        urdf_file = resolve_urdf(sec, "urdf", path.parent)
    frames = read_frames(sec, "frames")
    if any(used_erd) and example_robot_data_share() not in pkgs:
        pkgs.append(example_robot_data_share())
    composed = base is not None or bool(frames)
    if composed:
        try:
            text = compose_urdf(sec.label("name"), base, mounts or (), frames, text)
        except ComposeError as exc:
            raise InputError(str(exc), path, exc.key) from None
    locked = {}
    if sec.has("locked_joints"):
        table = sec.section("locked_joints")
        joints = movable_joints(text)
        by_name = {j.name: j for j in joints}
        values = {str(k): table.number(str(k)) for k in table.data}
        try:
            locked, unmatched = expand_patterns(values, [j.name for j in joints])
        except ValueError as exc:
            raise sec.error("locked_joints", str(exc)) from None
        if unmatched:
            raise table.error(unmatched[0], f"no movable joint of the URDF matches '{unmatched[0]}'",
                              [j.name for j in joints])
        for name, value in locked.items():
            j = by_name[name]
            if j.lower is not None and not j.lower - 1e-12 <= value <= j.upper + 1e-12:
                key = name if name in values else next(p for p in values if fnmatch.fnmatchcase(name, p))
                raise table.error(key, f"value {value} of '{name}' is outside its limits [{j.lower}, {j.upper}]")
        text = lock_joints(text, locked)
        composed = True
    for urdf_path, urdf_text in sources.items():
        check_meshes(sec, urdf_path, urdf_text, pkgs)
    if not composed:
        return urdf_file, None, base, locked
    return cache_urdf(sec.label("name"), text), text, base, locked


def read_robot_spec(path: Path) -> RobotSpec:
    """Parse and validate a robot spec file (URDF paths relative to the file)."""
    path = Path(path)
    sec = Section(load_mapping(path), path)
    sec.allow(KEYS)
    pkgs = []
    for entry in sec.strings("package_dirs", []):
        pkgs.append(example_robot_data_share() if entry == "example-robot-data" else (path.parent / entry).resolve())
    urdf, text, base, locked = _compose(sec, path, pkgs)
    flex = sec.strings("flexible_joints", [])
    n_f = len(flex)
    K_f = _matrix(sec, "K_f", n_f)
    B_f = _matrix(sec, "B_f", n_f) if sec.has("B_f") else np.zeros((n_f, n_f))
    base_joints = ()
    if base is not None:
        base_joints = base.elastic_dofs + base.actuated_dofs
        flex = base.elastic_dofs + flex
        K_f = _block_diag(np.diag(base.stiffness), K_f)
        B_f = _block_diag(np.diag(base.damping), B_f)
    for key, names in (("flexible_joints", flex), ("actuated_joints", sec.raw("actuated_joints", []))):
        names = names if isinstance(names, (list, tuple)) else []
        for name in names:
            if name in locked:
                raise sec.error("locked_joints", f"joint '{name}' is in {key} and locked")
    bounds = sec.section("K_a_bounds", {})
    bounds.allow(("min_per_tau_lim", "max_per_tau_lim"))
    kmin = bounds.number("min_per_tau_lim", 1.0, positive=True)
    kmax = bounds.number("max_per_tau_lim", 12.0, positive=True)
    if kmax < kmin:
        raise bounds.error("max_per_tau_lim", f"must be >= min_per_tau_lim ({kmin})")
    actuated = sec.strings("actuated_joints") if sec.has("actuated_joints") else None
    if actuated is None:
        import pinocchio as pin

        try:
            with native_stdout():
                model = pin.buildModelFromXML(text) if text is not None else pin.buildModelFromUrdf(str(urdf))
        except Exception as exc:  # pinocchio raises ValueError/RuntimeError on bad XML
            raise sec.error("urdf", f"pinocchio cannot load the URDF: {exc}") from None
        actuated = tuple(n for n in list(model.names)[1:] if n not in flex)
    keys = spec_collision_keys(sec, path.parent, example_robot_data_share())
    return RobotSpec(
        name=sec.label("name"), urdf=urdf, package_dirs=tuple(pkgs),
        flexible_joints=tuple(flex), K_f=K_f, B_f=B_f, actuated_joints=actuated,
        support_frame=sec.string("support_frame"), task_frame=sec.string("task_frame"),
        torque_limits=_limits(sec, "torque_limits"), position_limits=_limits(sec, "position_limits"),
        K_a_min_per_tau_lim=kmin, K_a_max_per_tau_lim=kmax, source=str(path),
        urdf_text=text, locked_joints=locked, base_joints=base_joints,
        disabled_pairs=collision_disabled_pairs(keys), pairs_declared=keys.declared, auto_pairs=keys.auto_pairs,
    )
