"""Build the report of a results folder: the library call behind ``wrenchplan report``.

The plan is loaded once (:func:`wrenchplan.io.plan_file.load_plan`: ``solution.json``, the
task and robot copies in ``inputs/``, the verdicts joined with ``verify*/verify.json``) and
its states re-analysed with that same task and model (``check_state``: optimised state,
unoptimised state, optimised state without the support contact) for the sets and matrices
``solution.json`` does not store. The polytope and vertex figures are drawn in a forked child
while this process reads the robot's meshes and draws the configuration and stiffness ones
(:mod:`wrenchplan.beside`; the same files either way). The report opens with the verdict banner; every number in
its tables is read from the stored plan, except the extent ratios and eigenvalues.
Files are written only through :mod:`wrenchplan.io.atomic`.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Mapping, Optional

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from ..beside import beside  # noqa: E402
from ..solve.check import PolytopeCheck, check_state  # noqa: E402
from ..errors import InputError, NumericalError, OutputExists  # noqa: E402
from ..io.atomic import atomic_output_dir, write_files_atomic  # noqa: E402
from ..io.plan_file import VERIFY_FOLDERS, StoredPlan, load_plan, verify_figures  # noqa: E402
from ..progress import progress  # noqa: E402
from . import Bullets, Document, Figure, Heading, Paragraph, to_figure  # noqa: E402
from .banner import kind_units, verdict_banner, verification_table  # noqa: E402
from .bodies_section import plan_solids, state_clearances  # noqa: E402
from ..collision.closest_pair import closest_body_pair  # noqa: E402
from .configuration_section import flex_unit, configuration_blocks, scene_surfaces  # noqa: E402
from .figures_stiffness import stiffness_blocks  # noqa: E402
from .figures_vertices import vertex_blocks  # noqa: E402
from .glb_scene import build_scene, nice_scale, scene_glb  # noqa: E402
from .html import render_html  # noqa: E402
from .viewer import view_blocks  # noqa: E402
from .markdown import figure_path, render_markdown  # noqa: E402
from .polytope_section import polytope_blocks  # noqa: E402
from ..io.robot_geometry import load_robot_geometry  # noqa: E402
from .summary_section import summary_blocks  # noqa: E402
from .unreachable_section import make_unreachable_report  # noqa: E402
from ..io.unreachable_file import read_unreachable  # noqa: E402

log = logging.getLogger("wrenchplan")
OUTPUTS = ("report.html", "report.md", "figures", "scene.glb")


@dataclass
class Analyses:
    """The stored plan and its re-analysis.

    ``folder`` is the folder name the report prints (``display_folder``: a temporary
    output folder is never named); ``units``: ``torque``/``contact`` constraint units and
    ``q_f``, the unit of the base deflection."""

    folder: Path
    stored: StoredPlan
    opt: PolytopeCheck
    unopt: PolytopeCheck
    no_contact: Optional[PolytopeCheck]
    no_contact_error: str = ""

    @property
    def record(self) -> Mapping:
        return self.stored.record

    @property
    def verdicts(self) -> Mapping:
        return self.stored.verdicts

    @property
    def units(self) -> dict:
        c = self.record["check"]["constraints"]
        out = kind_units(c["names"], c["units"])
        out.setdefault("torque", "N m")
        out["q_f"] = flex_unit(self.opt.model)
        return out


def analyse(stored: StoredPlan, display_folder: Path) -> Analyses:
    """Re-analyse the optimised, unoptimised and no-contact states with the plan's own task and model."""
    path = display_folder / "solution.json"
    task, model = stored.task, stored.model
    if "unoptimized" not in stored.states:
        raise InputError("no unoptimized state in this solution (solve the task again)", path, "unoptimized")
    try:
        opt = check_state(model, task, stored.state("optimized"))
        unopt = check_state(model, task, stored.state("unoptimized"))
    except NumericalError as exc:
        raise InputError(f"the stored state cannot be analysed: {exc}", path, "q") from None
    try:
        nc = check_state(model, task, stored.state("optimized"), with_contact=False)
        return Analyses(display_folder, stored, opt, unopt, nc)
    except NumericalError as exc:
        return Analyses(display_folder, stored, opt, unopt, None, str(exc))


def _shown(text: str, stored: StoredPlan, display_folder: Path) -> str:
    """``text`` with the folder the plan was loaded from replaced by the one shown."""
    return str(text).replace(str(stored.folder), str(display_folder))


def verification_blocks(a: Analyses, figures: Dict[str, list]) -> list:
    """The verification section of each state that has one: its numbers and figures."""
    blocks = []
    for name, sub in VERIFY_FOLDERS.items():
        if name not in a.stored.verification and sub not in figures:
            continue
        blocks.append(Heading("Verification" + ("" if name == "optimized" else " of the unoptimized state")))
        table = verification_table(sub, a.verdicts[name], a.stored.verification.get(name), a.units)
        if table is not None:
            blocks.append(table)
        else:
            blocks.append(Paragraph(f"`{sub}/` holds no verify.json with a verdict; its figures follow as they are."))
        for rel, png in figures.get(sub, []):
            stem = sub + "_" + rel[:-4].replace("/", "_")
            blocks.append(Figure(stem, f"Verification figure `{sub}/{rel}` (written by `wrenchplan verify`).", png))
    return blocks


def make_report(stored: StoredPlan, display_folder: Optional[Path] = None,
                verify_pngs: Optional[Dict[str, list]] = None) -> Dict[str, bytes]:
    """Every output file of the report, ``{relative path: bytes}``, computed in memory."""
    t0 = time.perf_counter()
    shown = Path(display_folder) if display_folder is not None else stored.folder
    rec = stored.record
    progress("report: re-analysing the stored states of %s", shown)
    a = analyse(stored, shown)
    doc = Document(f"wrenchplan report: {rec['task_name']} on {rec['robot']}")
    changes = [_shown(c, stored, shown) for c in stored.input_changes]
    doc.add(verdict_banner(a.verdicts["optimized"], stored.verification.get("optimized"), a.units, changes,
                           a.verdicts["unoptimized"], rec))
    summary_blocks(doc, a)
    progress("report: drawing the figures")
    far = beside(_polytope_and_vertex_blocks, a)  # half of the work, on the other core
    try:
        geo = load_robot_geometry(stored.model)  # pinocchio/coal read the visual meshes: about 2 s
        configuration, stiffness = configuration_blocks(a, geo, to_figure), stiffness_blocks(a, to_figure)
        scale, glb = _scene(a, geo)
        polytopes_and_vertices = far.result()
    finally:
        far.cancel()
    doc.add(*configuration, *view_blocks(glb, scale, "the plan in 3D"),
            *polytopes_and_vertices, *stiffness)
    pngs = verify_figures(stored.folder) if verify_pngs is None else verify_pngs
    doc.add(*verification_blocks(a, pngs))
    doc.add(Heading("Files"), Bullets([
        f"`scene.glb`: glTF scene of the robot in q* (every link with visual geometry, a grey skeleton for the links "
        f"without) with the polytopes at the task frame, force scale 1 N = {scale:g} m "
        "(a force f is drawn at p_e + scale f; Z-up world turned to glTF Y-up). One group node per layer: "
        "'robot q*', 'robot unoptimized' (translucent), 'polytopes', 'bodies' (support body, task object, "
        "'obstacle: <name>'; a half-space drawn as a finite slab), 'closest pair' (the witness points of the "
        "closest robot-body pair at q*), 'markers' (contact point, task frame origin).",
        f"Polytope meshes written by solve in `{shown}`: " + ", ".join(f"`{m}`" for m in rec.get("meshes", []))
        + " (the unoptimized state's under `unoptimized/`).",
        "`inputs/`: the task, robot spec and URDF this plan was solved with (the report analyses and draws these).",
        "`figures/`: every figure of this report as PNG (2D ones also as SVG); `report.md` and `report.html` hold the "
        "same content.",
    ]))
    files: Dict[str, bytes] = {"scene.glb": glb}
    for fig in doc.figures:
        files[figure_path(fig)] = fig.png
        if fig.svg is not None:
            files[figure_path(fig, "svg")] = fig.svg
    files["report.md"] = render_markdown(doc).encode("utf-8")
    files["report.html"] = render_html(doc).encode("utf-8")
    progress("report: %d figures (%d from verify) in %.1f s", len(doc.figures), sum(len(v) for v in pngs.values()),
             time.perf_counter() - t0)
    return files


def _polytope_and_vertex_blocks(a: Analyses) -> list:
    """The polytope and per-vertex sections, drawn in a forked child beside the others when
    a spare core allows (:func:`~wrenchplan.beside.beside`: the same bytes either way)."""
    return [*polytope_blocks(a, to_figure), *vertex_blocks(a, to_figure)]


def _scene(a: Analyses, geo) -> tuple:
    """``(force scale [m/N], GLB bytes)`` of the scene: groups ``robot q*``, ``robot unoptimized``,
    ``polytopes``, ``bodies``, ``closest pair``, ``markers`` (:mod:`.glb_scene`)."""
    rec, task = a.record, a.opt.task
    polys = {k: v for k, v in a.opt.mesh_polytopes().items() if not k.endswith(":moment")}  # forces only
    desired = polys.get("W_e_d", polys.get("W_e_d:force"))
    scale = nice_scale(float(np.abs(desired.vertices).max()))
    tool = np.asarray(task.position, float) + a.opt.analysis.task_position_error
    solids = plan_solids(task, rec["contact"]["point"])
    drawn = {s.name for s in solids}
    surfaces = scene_surfaces(task, rec["contact"]["point"])  # [support surface, task wall]: drawn where no body is
    surfaces = [s for s, body in zip(surfaces, ("support", "task")) if body not in drawn]
    pair = closest_body_pair(state_clearances(a.opt.model, task, rec["q"]))
    closest = None
    if pair is not None:
        label = {s.name: s.label for s in solids}.get(pair[0], pair[0])
        closest = (pair[1].on_robot, pair[1].on_body, pair[1].link, label, pair[1].distance)
    points = [(rec["contact"]["point"], (0.1, 0.1, 0.1, 1.0), "support contact point"),
              (tool, (0.12, 0.47, 0.71, 1.0), "task frame origin (force origin of the sets)")]
    q_unopt = rec.get("unoptimized", {}).get("q")
    scene = build_scene(geo, np.array(rec["q"], float), polys, tool, scale, surfaces, points, solids,
                        None if q_unopt is None else np.array(q_unopt, float), closest)
    return scale, scene_glb(scene)


def _is_map_folder(folder: Path) -> bool:
    """A folder written by ``wrenchplan map`` (``map.nc``, no ``solution.json``)."""
    return (folder / "map.nc").is_file() and not (folder / "solution.json").exists()


def make_map_report(folder: Path, display_folder: Optional[Path] = None) -> Dict[str, bytes]:
    """The report files of a map folder (:mod:`.map_section`)."""
    from .map_section import best_kept_plan, map_blocks

    shown = Path(display_folder) if display_folder is not None else Path(folder)
    doc = Document(f"wrenchplan report: feasibility map in {shown.name}")
    doc.add(*map_blocks(folder))
    best, glb = best_kept_plan(folder), None
    if best is None:
        doc.add(Paragraph("No 3D view: this map keeps no plans (`wrenchplan map --keep-plans` writes one per point)."))
    else:
        a = analyse(load_plan(best[0]), shown / "plans" / best[0].name)
        scale, glb = _scene(a, load_robot_geometry(a.stored.model))
        doc.add(*view_blocks(glb, scale, "the kept plan " + best[1]))
    files = {figure_path(f): f.png for f in doc.figures}
    files.update({"scene.glb": glb} if glb is not None else {})
    files.update({figure_path(f, "svg"): f.svg for f in doc.figures if f.svg is not None})
    files["report.md"] = render_markdown(doc).encode("utf-8")
    files["report.html"] = render_html(doc).encode("utf-8")
    return files


def existing_outputs(out: Path) -> List[Path]:
    return [out / n for n in OUTPUTS if (out / n).exists()]


def build_report(folder: Path, out: Optional[Path] = None, overwrite: bool = False,
                 display_folder: Optional[Path] = None) -> List[Path]:
    """Write ``report.html``, ``report.md``, ``figures/`` and ``scene.glb`` for the plan in
    ``folder`` into ``out`` (default: ``folder``), all or nothing; return the files written.

    ``display_folder``: the name of ``folder`` the report prints (default ``folder``), e.g.
    the final folder when ``solve --report`` builds the report inside its temporary output.
    Raises :class:`~wrenchplan.errors.InputError` (nothing written) for a missing or old
    ``solution.json``, a missing input copy, or an existing report without ``overwrite``.
    """
    folder = Path(folder)
    out = folder if out is None else Path(out)
    if (folder / "grid.json").is_file() and not (folder / "map.nc").is_file():
        raise InputError("a map folder without its map.nc (rerun the same `wrenchplan map` command: it resumes and "
                         "writes it)", folder / "map.nc")
    is_map = _is_map_folder(folder)
    unreachable = None if is_map else read_unreachable(folder)
    stored = None if is_map or unreachable is not None else load_plan(folder)
    found = existing_outputs(out)
    if found and not overwrite:
        raise OutputExists("a report", found[0])
    if unreachable is not None:
        files = make_unreachable_report(folder, unreachable, display_folder)
    else:
        files = make_map_report(folder, display_folder) if is_map else make_report(stored, display_folder)
    if out.is_dir():
        write_files_atomic(out, files, replace=("figures",))
    else:
        with atomic_output_dir(out, overwrite) as tmp:
            write_files_atomic(tmp, files)
    return sorted(out / rel for rel in files)
