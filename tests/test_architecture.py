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
    "nlopt": {"solve.cobyla"},
    "click": {"cli"},
    "matplotlib": {"report", "mast.figures", "map.figures"},
    "pinocchio": {
        "model",            # the wrapper of model/data for (E), Jacobians, K_geo
        "rotations",        # SO(3) log/Jlog/rpy/quaternion
        "io.robot_file",    # building the pinocchio model from URDF text
        "robot_build",      # URDF composition, locked joints checked against buildReducedModel, gravity sag
        "collision",        # GeometryModel / coal distances
        "verification",     # forward dynamics (ABA), Newton on the full equilibrium
        "sim",              # the simulation core: ABA, CRBA, frame kinematics, spring contacts
        "mast",             # the Chapter 2 dynamics: CRBA, Coriolis, ABA of the 28-DoF model
        "io.robot_geometry",  # visual meshes through the GeometryModel (for the report)
        "io.environment_file",    # SRDF disabled pairs through pinocchio's parser
        "solve.ik",         # PMI: crba and integrate on the configuration manifold
        "solve.seeding",
    },
}
# packages whose modules must not read or write files or the terminal themselves
PURE = ("statics", "verdict", "contacts", "surfaces", "solve.config_problem", "solve.config_terms", "solve.config_opt",
        "solve.stiffness_opt", "solve.restoration", "solve.unoptimized", "solve.seeding", "solve.ik",
        "solve.bounds", "solve.check", "solve.task_sanity")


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
    assert "report.build" in graph["api.library"]         # inside write_solution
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
    layers = ("wrenchplan.solve", "wrenchplan.verification", "wrenchplan.report", "wrenchplan.cli", "wrenchplan.map",
              "wrenchplan.api")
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
    for m in ("solve.config_problem", "solve.config_opt", "solve.config_terms"):
        imps = imports_of(MODULES[m])
        assert not any(i.startswith(("wrenchplan.solve.stiffness_opt", "wrenchplan.solve.algorithm",
                                     "wrenchplan.solve.restoration")) for i in imps), m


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


def surface_kind_branches(src: str) -> list:
    """The places in ``src`` that branch on a surface kind's name or class: ``== "plane"``,
    ``"bar" !=``, ``in ("plane", ...)``, ``isinstance(x, PlaneSurface)`` and the like."""
    import re

    kinds = r"""(?:"plane"|"bar"|'plane'|'bar')"""
    patterns = (rf"(?:==|!=)\s*{kinds}", rf"{kinds}\s*(?:==|!=)", rf"\bin\s*[(\[{{]\s*{kinds}",
                r"isinstance\([^)]*\b(?:PlaneSurface|BarSurface)\b")
    return [m.group(0) for pat in patterns for m in re.finditer(pat, src)]


def test_surface_kind_branch_detector_sees_each_form():
    """The detector of the next test finds each way of branching on a kind (it is not blind)."""
    for src in ('if s.kind == "plane":', "if 'bar' != kind:", 'if k in ("bar", "pipe"):',
                "ok = isinstance(s, (BarSurface, int))", 'isinstance(s, PlaneSurface)'):
        assert surface_kind_branches(src), src
    for src in ('TRAJ_KEYS = ("type", "plane", "direction")', 'SURFACE_KINDS[kind]', 'isinstance(s, Surface)'):
        assert not surface_kind_branches(src), src


def test_no_module_names_a_surface_kind_outside_surfaces():
    """Adding a surface kind touches one module plus a line in ``SURFACE_KINDS``: nobody
    outside wrenchplan/surfaces/ compares against a kind's name or tests its class."""
    bad = {}
    for m, p in MODULES.items():
        if m == "surfaces" or m.startswith("surfaces."):
            continue
        hits = surface_kind_branches(p.read_text(encoding="utf-8"))
        if hits:
            bad[m] = hits
    assert not bad, bad


# what a cli module may import from wrenchplan: the api, the errors, and named helpers that
# only format, parse or set up the process (None: any name); everything else goes through api
CLI_LIBRARY = {
    "api": None, "errors": None, "": {"__version__"}, "io.atomic": {"WRITTEN", "begin_command"},
    "io.results": {"dumps"}, "progress": {"PROGRESS"},
    "map.point": {"THREAD_VARS"},            # set before numpy is imported (one BLAS thread per map worker)
    "solve.diagnosis": {"errors_text"}, "statics.slack_groups": {"split_key"},   # text of the tables
}
CLI_BANNED = ("matplotlib", "xarray", "netCDF4", "h5netcdf", "scipy", "pinocchio", "coal", "trimesh", "nlopt")


def _cli_library_imports(path: Path) -> list:
    """``(module, name)`` for every wrenchplan import of a cli module outside ``cli``
    (``name`` None for ``import wrenchplan.x``), and ``(package, None)`` for a banned package."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for a in node.names:
                out.append((a.name, None))
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                base = node.module or ""
            else:  # cli/x.py: level 1 is wrenchplan.cli, level 2 wrenchplan
                up = ["cli"][: 2 - node.level]
                base = ".".join(["wrenchplan", *up, *([node.module] if node.module else [])])
            out += [(base, a.name) for a in node.names]
    return out


def test_cli_commands_parse_call_the_api_and_print():
    """Every cli module imports from wrenchplan only :data:`CLI_LIBRARY` (api, errors and the
    named formatting/set-up helpers) and its cli siblings, and none of matplotlib, xarray,
    NetCDF, scipy, pinocchio, trimesh, nlopt; no cli module draws a figure, writes a NetCDF or
    JSON file or opens an atomic output itself (that is the library's, behind api)."""
    bad = []
    cli = {m: p for m, p in MODULES.items() if m == "cli" or m.startswith("cli.")}
    assert {"cli.solve", "cli.modes", "cli.simulate", "cli.verify", "cli.robot", "cli.map"} <= set(cli)
    for m, p in sorted(cli.items()):
        for module, name in _cli_library_imports(p):
            if module.split(".")[0] in CLI_BANNED:
                bad.append((m, module))
                continue
            if module != "wrenchplan" and not module.startswith("wrenchplan."):
                continue
            rel = module[len("wrenchplan."):] if module != "wrenchplan" else ""
            if rel == "cli" or rel.startswith("cli."):
                continue
            if name is None or rel not in CLI_LIBRARY:
                bad.append((m, module if name is None else f"{module}.{name}"))
            elif CLI_LIBRARY[rel] is not None and name not in CLI_LIBRARY[rel]:
                bad.append((m, f"{module}.{name}"))
        src = p.read_text(encoding="utf-8")
        for call in (".savefig(", ".to_netcdf(", "atomic_output_dir", "write_text(", "write_bytes("):
            if call in src:
                bad.append((m, call))
    assert not bad, f"cli modules reaching past the api: {bad}"
