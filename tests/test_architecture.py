"""The layering the README's "Architecture" section states, checked on the imports.

Parsed with ``ast`` (nothing is imported): a module's imports are every ``import`` and
``from ... import`` statement in it, at any depth (lazy imports count too).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "wrenchplan"

# the only modules that may import these third-party packages, and why (README "Architecture")
ALLOWED = {
    "nlopt": {"cobyla"},
    "click": {"cli"},
    "matplotlib": {"report", "cli", "mast.figures", "map.figures"},
    "pinocchio": {
        "model",            # the wrapper of model/data for (E), Jacobians, K_geo
        "rotations",        # SO(3) log/Jlog/rpy/quaternion
        "io.robot_file",    # building the pinocchio model from URDF text
        "robot_build",      # URDF composition, locked joints checked against buildReducedModel, gravity sag
        "collision",        # GeometryModel / coal distances
        "verification",     # forward dynamics (ABA), Newton on the full equilibrium
        "mast",             # the Chapter 2 dynamics: CRBA, Coriolis, ABA of the 28-DoF model
        "io.robot_geometry",  # visual meshes through the GeometryModel (for the report)
        "io.environment_file",    # SRDF disabled pairs through pinocchio's parser
        "ik",               # PMI: crba and integrate on the configuration manifold
        "seeding",
    },
}
# packages whose modules must not read or write files or the terminal themselves
PURE = ("analysis", "stiffness", "polytope", "wrench_space", "feasibility", "verdict", "response",
        "contacts", "config_problem", "config_terms", "config_opt", "stiffness_opt", "restoration",
        "unoptimized", "seeding", "surface", "wrench_set", "ik")


def module_name(path: Path) -> str:
    rel = path.relative_to(PKG).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)


def imports_of(path: Path) -> set:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    name = module_name(path)
    package = name.split(".")[:-1] if path.name != "__init__.py" else name.split(".")
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                out.add(node.module or "")
            else:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(["wrenchplan", *base, *([node.module] if node.module else [])])
                out.add(mod)
                for a in node.names:
                    out.add(f"{mod}.{a.name}")
    return out


MODULES = {module_name(p): p for p in PKG.rglob("*.py")}


def _known(name: str):
    """The wrenchplan module a dotted name imports (``wrenchplan.a.b`` -> ``"a.b"``; the package
    itself is ``""``), or its longest known prefix (``wrenchplan.a.b.Name`` -> ``"a.b"``);
    ``None`` outside wrenchplan."""
    if name != "wrenchplan" and not name.startswith("wrenchplan."):
        return None
    parts = name.split(".")[1:]
    while parts and ".".join(parts) not in MODULES:
        parts.pop()
    return ".".join(parts)


def import_graph() -> dict:
    """``{module: {imported wrenchplan module: line}}`` over every ``import`` / ``from ... import``
    at any depth (lazy ones too). ``from pkg import name`` imports ``pkg.name`` when that is a
    module, else ``pkg`` (``pkg/__init__.py`` is module ``pkg``; the package's own is ``""``)."""
    graph = {}
    for mod, path in MODULES.items():
        parts = mod.split(".") if mod else []
        package = parts if path.name == "__init__.py" else parts[:-1]
        out = {}
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                for a in node.names:
                    target = _known(a.name)
                    if target is not None:
                        out.setdefault(target, node.lineno)
            elif isinstance(node, ast.ImportFrom):
                if node.level == 0:
                    base = node.module or ""
                else:
                    up = package[: len(package) - node.level + 1]
                    base = ".".join(["wrenchplan", *up, *([node.module] if node.module else [])])
                target = _known(base)
                if target is None:
                    continue
                for a in node.names:
                    sub = f"{base}.{a.name}"[len("wrenchplan."):]
                    out.setdefault(sub if sub in MODULES else target, node.lineno)
        out.pop(mod, None)
        graph[mod] = out
    return graph


def import_cycles(graph: dict) -> list:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(n):
        index[n] = low[n] = len(index)
        stack.append(n)
        on_stack.add(n)
        for w in graph[n]:
            if w not in index:
                visit(w)
                low[n] = min(low[n], low[w])
            elif w in on_stack:
                low[n] = min(low[n], index[w])
        if low[n] == index[n]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == n:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for n in sorted(graph):
        if n not in index:
            visit(n)
    return found


def _shortest_cycle(graph: dict, start: str, members: set) -> list:
    """One shortest import path from ``start`` back to itself inside its component (BFS)."""
    paths, seen = [[start]], {start}
    while paths:
        path = paths.pop(0)
        for w in sorted(graph[path[-1]]):
            if w == start:
                return path + [start]
            if w in members and w not in seen:
                seen.add(w)
                paths.append(path + [w])
    return [start]


def test_import_graph_sees_lazy_and_submodule_imports():
    """The extractor is not blind: a function-level import and ``from . import submodule``."""
    graph = import_graph()
    assert "report.build" in graph["api"]                 # inside write_solution
    assert "verification.dynamics" in graph["verification.run"]  # ``from . import dynamics``
    assert "verification" not in graph["verification.run"]
    assert "api" in graph[""]                             # the package's lazy public API


def test_no_import_cycles_lazy_imports_included():
    """0 import cycles (README "Architecture"): every module can be imported before everything
    that imports it, function-level imports counted like the others."""
    graph = import_graph()
    cycles = import_cycles(graph)
    lines = []
    for comp in cycles:
        members = set(comp)
        lines.append(" -> ".join(m or "wrenchplan" for m in _shortest_cycle(graph, comp[0], members)))
        lines += [f"    {m or 'wrenchplan'}:{ln} imports {t or 'wrenchplan'}"
                  for m in comp for t, ln in sorted(graph[m].items()) if t in members]
    assert not cycles, "import cycles:\n" + "\n".join(lines)


def allowed(mod: str, owners: set) -> bool:
    return any(mod == o or mod.startswith(o + ".") for o in owners)


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_third_party_packages_only_where_the_readme_says(package):
    bad = sorted(m for m, p in MODULES.items()
                 if any(i == package or i.startswith(package + ".") for i in imports_of(p)) and not allowed(m, ALLOWED[package]))
    assert not bad, f"{package} imported outside its allowed modules: {bad}"


def test_io_imports_no_analysis_or_command_layers():
    layers = ("wrenchplan.state_check", "wrenchplan.state_check", "wrenchplan.verification", "wrenchplan.verification",
              "wrenchplan.report", "wrenchplan.cli", "wrenchplan.map", "wrenchplan.algorithm", "wrenchplan.algorithm")
    bad = {m: sorted(i for i in imports_of(p) if i.startswith(layers))
           for m, p in MODULES.items() if m.startswith("io")}
    assert not {m: v for m, v in bad.items() if v}


def test_pure_modules_touch_no_files_or_terminal():
    banned = ("wrenchplan.io", "wrenchplan.cli", "click", "matplotlib", "json", "yaml")
    bad = {}
    for m, p in MODULES.items():
        if allowed(m, set(PURE)):
            hits = sorted(i for i in imports_of(p) if i.startswith(banned))
            src = p.read_text(encoding="utf-8")
            if "open(" in src or ".write_text(" in src or ".read_text(" in src or "print(" in src:
                hits.append("file or terminal I/O")
            if hits:
                bad[m] = hits
    assert not bad


def test_pure_modules_do_not_reach_back_into_later_stages():
    """The configuration problem does not import the stiffness stage or the solve."""
    for m in ("config_problem", "config_opt", "config_terms"):
        imps = imports_of(MODULES[m])
        assert not any(i.startswith(("wrenchplan.stiffness_opt", "wrenchplan.algorithm", "wrenchplan.algorithm",
                                     "wrenchplan.restoration")) for i in imps), m


def test_no_module_names_a_contact_kind_outside_contacts():
    """Adding a contact kind touches one module plus a registry line: nobody else branches on kinds."""
    bad = []
    for m, p in MODULES.items():
        if m.startswith("contacts"):
            continue
        src = p.read_text(encoding="utf-8")
        for kind in ('"bilateral"', '"friction"', "'bilateral'", "'friction'"):
            if f"== {kind}" in src or f"!= {kind}" in src:
                bad.append((m, kind))
    assert not bad, bad
