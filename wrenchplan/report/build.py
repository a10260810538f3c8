"""Build the report of a solution directory: the library call behind ``wrenchplan report``.

The plan is re-analysed from its task and robot files (``check_state``: optimised state,
unoptimised state, optimised state without the support contact) for the sets and matrices
``solution.json`` does not store; every number in the report's tables is read from
``solution.json`` itself, except the extent ratios and eigenvalues, which it does not hold.
"""

from __future__ import annotations

import logging
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from ..check import PolytopeCheck, check_state, load_task_and_model  # noqa: E402
from ..errors import InputError, NumericalError  # noqa: E402
from ..io.solution_file import read_solution  # noqa: E402
from ..state import State  # noqa: E402
from . import Bullets, Document, Figure, Heading, Paragraph, Table, fmt_num, fmt_vec, to_figure  # noqa: E402
from .figures_polytopes import polytope_blocks  # noqa: E402
from .figures_stiffness import stiffness_blocks  # noqa: E402
from .figures_vertices import vertex_blocks  # noqa: E402
from .glb_scene import build_scene, nice_scale, scene_glb  # noqa: E402
from .html import render_html  # noqa: E402
from .markdown import figure_path, render_markdown  # noqa: E402
from .robot_render import configuration_blocks, load_robot_geometry, scene_surfaces  # noqa: E402

log = logging.getLogger("wrenchplan")
OUTPUTS = ("report.html", "report.md", "figures", "scene.glb")


@dataclass
class Analyses:
    """The solution record and its re-analysis."""

    folder: Path
    record: dict
    opt: PolytopeCheck
    unopt: PolytopeCheck
    no_contact: Optional[PolytopeCheck]
    no_contact_error: str = ""


def state_of(rec: dict) -> State:
    return State(np.array(rec["q"], float), np.array(rec["tau_a"], float), np.array(rec["f_c"], float),
                 np.array(rec["K_a"], float))


def analyse(folder: Path, record: dict) -> Analyses:
    """Re-analyse the optimised, unoptimised and no-contact states from the task file."""
    path = folder / "solution.json"
    task_file = Path(record.get("task_file") or "")
    if not task_file.is_file():
        raise InputError(f"task file not found: {task_file}", path, "task_file")
    task, model = load_task_and_model(task_file)
    if list(model.joint_names) != list(record["joint_names"]):
        raise InputError("the robot of the task file no longer has the joints of this solution", path, "joint_names")
    try:
        opt = check_state(model, task, state_of(record))
        unopt = check_state(model, task, state_of(record["unoptimized"]))
    except NumericalError as exc:
        raise InputError(f"the stored state cannot be analysed: {exc}", path, "q") from None
    try:
        return Analyses(folder, record, opt, unopt, check_state(model, task, state_of(record), with_contact=False))
    except NumericalError as exc:
        return Analyses(folder, record, opt, unopt, None, str(exc))


def make_report(folder: Path, record: Optional[dict] = None) -> Dict[str, bytes]:
    """Every output file of the report, ``{relative path: bytes}``, computed in memory."""
    t0 = time.perf_counter()
    folder = Path(folder)
    record = read_solution(folder) if record is None else record
    a = analyse(folder, record)
    geo = load_robot_geometry(Path(record["urdf"]), record.get("package_dirs", []))
    doc = Document(f"wrenchplan report: {record['task_name']} on {record['robot']}")
    summary_blocks(doc, a)
    doc.add(*configuration_blocks(a, geo, to_figure))
    doc.add(*polytope_blocks(a, to_figure))
    doc.add(*vertex_blocks(a, to_figure))
    doc.add(*stiffness_blocks(a, to_figure))
    verify_figs = verification_blocks(doc, folder)
    scale, glb = _scene(a, geo)
    doc.add(Heading("Files"), Bullets([
        f"`scene.glb`: glTF scene of the robot in q* with the polytopes at the task frame, force scale 1 N = {scale:g} m "
        "(a force f is drawn at p_e + scale f; Z-up world turned to glTF Y-up).",
        f"Polytope meshes written by solve in `{folder}`: " + ", ".join(f"`{m}`" for m in record.get("meshes", []))
        + " (the unoptimized state's under `unoptimized/`).",
        "`figures/`: every figure of this report as PNG (2D ones also as SVG); `report.md` and this page hold the same content.",
    ]))
    files: Dict[str, bytes] = {"scene.glb": glb}
    for fig in doc.figures:
        files[figure_path(fig)] = fig.png
        if fig.svg is not None:
            files[figure_path(fig, "svg")] = fig.svg
    files["report.md"] = render_markdown(doc).encode("utf-8")
    files["report.html"] = render_html(doc).encode("utf-8")
    log.info("report: %d figures (%d from verify/) in %.1f s", len(doc.figures), verify_figs, time.perf_counter() - t0)
    return files


def _scene(a: Analyses, geo) -> tuple:
    rec = a.record
    polys = {k: v for k, v in a.opt.mesh_polytopes().items() if not k.endswith(":moment")}  # forces only
    desired = polys.get("W_e_d", polys.get("W_e_d:force"))
    scale = nice_scale(float(np.abs(desired.vertices).max()))
    tool = np.array(rec["task_pose"]["position"], float) + a.opt.analysis.task_position_error
    surfaces = scene_surfaces(a.opt.task, rec)
    points = [(rec["contact"]["point"], (0.1, 0.1, 0.1, 1.0), "support contact point"),
              (tool, (0.12, 0.47, 0.71, 1.0), "task frame origin (force origin of the sets)")]
    scene = build_scene(geo, np.array(rec["q"], float), polys, tool, scale, surfaces, points)
    return scale, scene_glb(scene)


def _stage_rows(rec: dict) -> list:
    t, e = rec.get("timings", {}), rec.get("evaluations", {})
    rows = [[f"time: {k}", f"{v:.2f} s"] for k, v in t.items()]
    rows += [[f"evaluations: {k}", str(v)] for k, v in e.items()]
    rows.append(["configuration optimization (3.33)", str(rec.get("config_optimization", {}).get("status", "n/a"))])
    rows.append(["stiffness optimization (3.34)", str(rec.get("stiffness_optimization", {}).get("status", "n/a"))])
    return rows


def contact_text(c: dict) -> str:
    if c["type"] == "friction":
        return f"frictional point contact, mu = {c['mu']:g}"
    extra = f", alpha_moment = {c['alpha_moment']:g} N m" if c.get("rows") == 6 else ""
    return f"bilateral holding, {c['rows']} rows, alpha = {c['alpha']:g} N{extra}"


def thesis_rows(rec: dict) -> list:
    """Rows of the Table 3.2/3.3 layout: task (xi_e^d, f_e*, df_e^i), results (time, xi_c, vec(K_a*))."""
    f0 = np.array(rec["f_e_nominal"], float)
    V = np.array(rec["wrench_vertices"], float)
    deltas = (V[1:] if rec.get("wrench_set_kind") == "simplex" else V) - f0
    K = np.array(rec["K_a"], float)
    vec = np.diag(K) if np.allclose(K, np.diag(np.diag(K))) else K.ravel()
    return [["task", fmt_vec(rec["task_pose"]["position"], 3), fmt_vec(f0, 2), ", ".join(fmt_vec(d, 2) for d in deltas)],
            ["results", "Time (s)", "xi_c (m)", "vec(K_a*) (" + ("N m/rad" if "N m" in rec["check"]["constraints"]["units"]
                                                                  else "N/m") + ")"],
            ["", f"{rec['timings']['total']:.2f}", fmt_vec(rec["contact"]["point"], 3), fmt_vec(vec, 2, ", ")]]


def summary_blocks(doc: Document, a: Analyses) -> None:
    """Summary, solve stages and the thesis-layout table, all from ``solution.json``."""
    rec, u = a.record, a.record["unoptimized"]
    b, ub = rec["binding"], u["binding"]
    again = a.opt.analysis.check.min_slack
    rows = [["task", f"{rec['task_name']} (`{rec['task_file']}`)"],
            ["robot", f"{rec['robot']} (`{rec.get('robot_file')}`), {len(rec['flexible_joints'])} flexible + "
                      f"{len(rec['actuated_joints'])} actuated joints"],
            ["contact type", contact_text(rec["contact"])],
            ["verdict", rec["verdict"].upper()],
            ["feasibility margin (min slack)", f"{rec['min_slack']:.3f} {b['unit']}"],
            ["binding constraint", f"{b['constraint']} at vertex {b['vertex']} ({b['kind']})"],
            ["state problems", "; ".join(rec["state_problems"]) or "none"],
            ["unoptimized state", f"{'FEASIBLE' if u['feasible'] else 'INFEASIBLE'}, margin {u['min_slack']:.3f} "
                                  f"{ub['unit']}, binding {ub['constraint']} at vertex {ub['vertex']}"],
            ["fraction of W_e^d inside W_e", fmt_num(rec["check"]["polytopes"]["coverage_of_W_e_d"])]]
    doc.add(Heading("Summary"), Table("summary", ["item", "value"], rows),
            Paragraph("Wrenches are applied by the robot on the environment, in the world frame (N, N m)."),
            Table("solve", ["stage", "value"], _stage_rows(rec), "Solve time per stage and evaluations."),
            Heading("Plan in the layout of thesis Tables 3.2 / 3.3", 3),
            Table("thesis", ["#", "xi_e^d (m)", "f_e* (N)", "df_e^i (N)"], thesis_rows(rec),
                  "df_e^i = vertices of W_e^d minus f_e*; xi_c: support contact point at q*; time: total solve time."))
    sc = rec["check"]["state_checks"]
    doc.add(Table("state", ["quantity", "value"], [
        ["q_f* (base deflection)", fmt_vec(rec["q_f"], 4)], ["f_c* (N)", fmt_vec(rec["f_c"], 2)],
        ["tau_a*", fmt_vec(rec["tau_a"], 2)], ["max |(E) residual| (N m)", f"{sc['equilibrium_residual_max']:.2e}"],
        ["task position error (m)", f"{sc['task_position_error']:.2e}"],
        ["support surface error (m)", f"{sc['contact_surface_error']:.2e}"]], "Nominal state (solution.json)."))
    agree = abs(again - rec["min_slack"]) <= 1e-6 * max(1.0, abs(rec["min_slack"]))
    doc.add(Paragraph(f"Re-analysis from the task and robot files gives min slack {again:.6g} "
                      f"({'agrees with' if agree else 'DIFFERS from'} solution.json: {rec['min_slack']:.6g})"
                      + ("." if agree else "; the files changed since the solve.")))


def verification_blocks(doc: Document, folder: Path) -> int:
    """Top-level scalars of ``verify*/verify.json`` and every PNG under ``verify/`` and
    ``verify_unoptimized/`` (written by ``wrenchplan verify``); returns the figure count."""
    import json

    count = 0
    for sub, title in (("verify", "Verification"), ("verify_unoptimized", "Verification of the unoptimized state")):
        vdir = folder / sub
        if not vdir.is_dir():
            continue
        doc.add(Heading(title))
        vj = vdir / "verify.json"
        if vj.is_file():
            try:
                data = json.loads(vj.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                data = {}
                doc.add(Paragraph(f"{sub}/verify.json unreadable: {exc}"))
            rows = [[str(k), "n/a" if v is None else str(v)] for k, v in data.items()
                    if v is None or isinstance(v, (str, int, float, bool))]
            doc.add(Table(sub, ["field", "value"], rows, f"Top-level fields of {sub}/verify.json."))
        for p in sorted(vdir.rglob("*.png")):
            name = sub + "_" + "_".join(p.relative_to(vdir).with_suffix("").parts)
            doc.add(Figure(name, f"Verification figure `{sub}/{p.relative_to(vdir).as_posix()}`.", p.read_bytes()))
            count += 1
    return count


def existing_outputs(out: Path) -> List[Path]:
    return [out / n for n in OUTPUTS if (out / n).exists()]


def write_files(files: Dict[str, bytes], out: Path) -> List[Path]:
    """Write ``files`` into a temporary folder beside/inside ``out``, then move them into
    ``out`` (replacing older report files); on any error nothing is left behind."""
    out = Path(out)
    base = out if out.is_dir() else out.parent
    base.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".report.tmp-", dir=base))
    try:
        for rel, data in files.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        if not out.exists():
            os.replace(tmp, out)
        else:
            for entry in sorted(os.listdir(tmp)):
                target = out / entry
                if target.is_dir():
                    old = out / f".{entry}.old-{os.getpid()}"
                    os.replace(target, old)
                    os.replace(tmp / entry, target)
                    shutil.rmtree(old, ignore_errors=True)
                else:
                    os.replace(tmp / entry, target)
            tmp.rmdir()
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return sorted(out / rel for rel in files)


def build_report(folder: Path, out: Optional[Path] = None, overwrite: bool = False) -> List[Path]:
    """Write ``report.html``, ``report.md``, ``figures/`` and ``scene.glb`` for the
    ``solution.json`` in ``folder`` into ``out`` (default: ``folder``); return the files.

    Raises :class:`~wrenchplan.errors.InputError` (nothing written) for a missing or old
    ``solution.json``, a missing URDF or task file, or an existing report without
    ``overwrite``.
    """
    folder = Path(folder)
    out = folder if out is None else Path(out)
    record = read_solution(folder)
    found = existing_outputs(out)
    if found and not overwrite:
        raise InputError("a report exists already; pass --overwrite to replace it", found[0])
    return write_files(make_report(folder, record), out)
