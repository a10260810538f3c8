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
