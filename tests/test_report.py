"""``wrenchplan report``: the report builds for a dual-Panda reference task and the tiny robot,
every figure it references exists, its tables hold the numbers of ``solution.json``, and bad
input exits 2 without writing anything.

The dual-Panda plan is thesis Table 3.2 scenario I (``tasks/bilateral_I.yaml``) solved with
a small evaluation budget (the full budget takes ~50 s; the report does not depend on it).
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import time
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.io.ownership import MARKER
from wrenchplan.cli.main import cli
from wrenchplan.io.solution_file import write_plan
from wrenchplan.api import solve_file

from conftest import ROOT, TINY_TASK

PNG = b"\x89PNG\r\n\x1a\n"
NUM = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


@pytest.fixture(scope="session")
def panda_report(tmp_path_factory):
    """bilateral_I solved with ``solve --report`` (small budget): the report in the solution directory."""
    base = tmp_path_factory.mktemp("panda")
    data = yaml.safe_load((ROOT / "tasks" / "bilateral_I.yaml").read_text())
    data["robot"] = str(ROOT / "robots" / "dual_panda.yaml")
    data["solver"] = {"seed": 0, "max_evals": {"config": 300, "stiffness": 200}}
    task = base / "bilateral_I_fast.yaml"
    task.write_text(yaml.safe_dump(data))
    folder = base / "sol"
    result = CliRunner().invoke(cli, ["-q", "solve", str(task), "--out", str(folder), "--report", "--formats", "ply"])
    assert result.exit_code in (0, 1), result.output
    return folder, folder, None


_TINY = {}


def tiny_report_dir(tmp_path_factory):
    """The tiny robot's plan with a verify/ folder, reported through ``report DIR --out OTHER``
    (built once per test process; ``test_report_browser`` uses it too)."""
    if "dirs" in _TINY:
        return _TINY["dirs"]
    base = tmp_path_factory.mktemp("tiny")
    folder = base / "sol"
    folder.mkdir()
    write_plan(solve_file(TINY_TASK), folder, ("ply",))
    (folder / "verify").mkdir()
    (folder / "verify" / "verify.json").write_text(json.dumps(failing_verification(folder)))
    shutil.copy(_probe_png(base), folder / "verify" / "tracking.png")
    with open(folder / "inputs" / "task.yaml", "a", encoding="utf-8") as fh:  # an input edited after the solve
        fh.write("# edited after the solve\n")
    out = base / "report"
    t0 = time.perf_counter()
    result = CliRunner().invoke(cli, ["-q", "report", str(folder), "--out", str(out)])
    seconds = time.perf_counter() - t0
    assert result.exit_code == 0, result.output
    assert result.output.strip().endswith("report.html")
    _TINY["dirs"] = (folder, out, seconds)
    return _TINY["dirs"]


@pytest.fixture(scope="session")
def tiny_report(tmp_path_factory):
    return tiny_report_dir(tmp_path_factory)


SIM = {"passed": False, "max_slip_mm": 3.25, "rms_error": [1.5, 0.25, 0.75], "error_unit": "N", "max_error": 4.5,
       "peak_torque_utilization": 0.875, "problems": ["support slipped 3.25 mm (tolerance 1 mm)"]}


def failing_verification(folder: Path) -> dict:
    """A ``verify.json`` whose static part passes and whose simulation fails: the stored
    verdict joined with both parts (as ``wrenchplan verify --simulate`` writes it)."""
    from wrenchplan.verdict import Verdict

    rec = json.loads((folder / "solution.json").read_text())
    names = rec["check"]["constraints"]["names"]
    points = [{"label": f"vertex {v['vertex']}", "slacks": {n: v["slacks"][n] - 0.5 for n in names}}
              for v in rec["check"]["vertices"]]
    nonlinear = {"passed": True, "min_slack": min(min(p["slacks"].values()) for p in points)}
    verdict = Verdict.from_dict(rec["verdict"]).with_verification(nonlinear, SIM)
    assert verdict.status == "fails-simulation"
    return {"verdict": verdict.to_dict(), "nonlinear": {**nonlinear, "points": points}, "simulation": SIM}


def _probe_png(base: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    path = base / "probe.png"
    fig.savefig(path)
    plt.close(fig)
    return path


# ----------------------------------------------------------------------------- parsing
def md_tables(text: str) -> dict:
    """``{key: rows}`` of the tables after ``<!-- table: key -->``, header row first."""
    tables, lines = {}, text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"<!-- table: (\S+) -->", line)
        if not m:
            continue
        rows = []
        for row in lines[i + 1:]:
            if not row.startswith("|"):
                break
            cells = re.split(r"(?<!\\)\|", row.strip())[1:-1]
            if not all(set(c.strip()) <= {"-"} for c in cells):
                rows.append([c.strip().replace("\\|", "|").replace("\\*", "*").replace("`", "") for c in cells])
        tables[m.group(1)] = rows
    return tables


class _HTMLTables(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tables, self.images, self._key, self._cell = {}, [], None, None
        self.headers = {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._key = a.get("id")
            self.tables[self._key] = []
        elif tag == "tr" and self._key:
            self.tables[self._key].append([])
        elif tag in ("td", "th") and self._key:
            self._cell = ""
            if tag == "th":
                self.headers.setdefault(self._key, []).append(len(self.tables[self._key]) - 1)
        elif tag == "img":
            self.images.append(a)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[self._key][-1].append(self._cell.strip())
            self._cell = None
        elif tag == "table":
            self._key = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def html_parts(text: str) -> _HTMLTables:
    p = _HTMLTables()
    p.feed(text)
    return p


def nums(cell: str) -> np.ndarray:
    return np.array([float(x) for x in NUM.findall(cell)])


def close(printed: np.ndarray, value, digits: int) -> bool:
    value = np.ravel(np.asarray(value, dtype=float))
    return printed.shape == value.shape and bool(np.all(np.abs(printed - value) <= 0.5 * 10.0 ** -digits + 1e-12))


# ----------------------------------------------------------------------------- tests
@pytest.fixture(params=["panda", "tiny"])
def report(request):
    return request.getfixturevalue(f"{request.param}_report")


def test_report_files_and_figures_exist(report):
    folder, out, _ = report
    for name in ("report.html", "report.md", "scene.glb"):
        assert (out / name).is_file(), name
    md = (out / "report.md").read_text()
    links = re.findall(r"\]\((figures/[^)]+)\)", md)
    pngs = [link for link in links if link.endswith(".png")]
    assert len(pngs) >= 11 and any(link.endswith(".svg") for link in links)
    for link in links:
        assert (out / link).is_file() and (out / link).stat().st_size > 1000, link
        if link.endswith(".png"):
            assert (out / link).read_bytes()[:8] == PNG
    html = (out / "report.html").read_text()
    parts = html_parts(html)
    assert len(parts.images) == len(pngs)
    by_name = {Path(p).stem: (out / p).read_bytes() for p in pngs}
    for img in parts.images:
        assert img["src"].startswith("data:image/png;base64,")
        assert base64.b64decode(img["src"].split(",", 1)[1]) == by_name[img["id"][4:]]
        assert img["alt"]
    assert not re.search(r"<link|@import|https?://|src=\"(?!data:)", html), "report.html must be self-contained"
    assert html.count("<script") == 2  # the 3D view's bundle and its mount call (tests/test_report_browser.py)
    mask = os.umask(0)
    os.umask(mask)
    assert (out / "report.html").stat().st_mode & 0o777 == 0o666 & ~mask  # the umask, not 0600
    assert (out / "figures").stat().st_mode & 0o777 == 0o777 & ~mask
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [MARKER]  # no staging folder left behind


def test_tables_hold_solution_numbers(report):
    folder, out, _ = report
    rec = json.loads((folder / "solution.json").read_text())
    md = md_tables((out / "report.md").read_text())
    # HTML and Markdown hold the same tables
    assert html_parts((out / "report.html").read_text()).tables == md
    assert len(md["thesis"]) == 2 and len(md["thesis_results"]) == 2  # a header row and one data row each
    task, res = md["thesis"][1], md["thesis_results"][1]
    f0 = np.array(rec["f_e_nominal"])
    V = np.array(rec["wrench_vertices"])
    deltas = (V[1:] if rec["wrench_set_kind"] == "simplex" else V) - f0
    assert close(nums(task[0]), rec["task_pose"]["position"], 3)
    assert close(nums(task[1]), f0, 2)
    assert close(nums(task[2]), deltas, 2)
    assert close(nums(res[0]), rec["timings"]["total"], 2)
    assert close(nums(res[1]), rec["contact"]["point"], 3)
    assert close(nums(res[2]), np.diag(rec["K_a"]), 2)
    summary = dict(md["summary"][1:])
    ver = folder / "verify" / "verify.json"
    status = json.loads(ver.read_text())["verdict"]["status"] if ver.is_file() else rec["verdict"]["status"]
    assert summary["verdict"] == status.upper()
    assert close(nums(summary["feasibility margin (min slack)"]), rec["min_slack"], 3)
    b = rec["binding"]
    assert summary["binding constraint"] == f"{b['constraint']} at vertex {b['vertex']} ({b['kind']})"
    solve = dict(md["solve"][1:])
    for stage, t in rec["timings"].items():
        assert close(nums(solve[f"time: {stage}"]), t, 2)
    for key, n in rec["evaluations"].items():
        assert solve[f"evaluations: {key}"] == str(n)
    # one row per checked wrench of the task's set, each wrench once
    assert len(md["vertices"]) - 1 == len(rec["check"]["vertices"]) == len(rec["wrench_vertices"])
    assert len({tuple(np.round(v, 9)) for v in rec["wrench_vertices"]}) == len(rec["wrench_vertices"])
    for row, v in zip(md["vertices"][1:], rec["check"]["vertices"]):
        assert int(row[0]) == v["vertex"] and close(nums(row[1]), v["f_e"], 2) and close(nums(row[3]), v["min_slack"], 3)
    vols = {(r[0], r[1]): r[2] for r in md["volumes"][1:]}
    for label, r in (("optimized", rec), ("unoptimized", rec["unoptimized"])):
        for key, s in r["check"]["polytopes"]["sets"].items():
            assert float(vols[(label, key)]) == pytest.approx(s["volume"], rel=1e-5)
    state = dict(md["state"][1:])
    q_f = next(k for k in state if k.startswith("q_f* (base deflection, "))
    assert close(nums(state[q_f]), rec["q_f"], 4)
    assert close(nums(state["f_c* (N)"]), rec["f_c"], 2)
    assert len(md["extent_ratios"]) == 1 + len(f0)


def test_glb_scene_opens_with_robot_and_sets(report):
    import trimesh

    _, out, _ = report
    scene = trimesh.load(out / "scene.glb")
    names = list(scene.geometry)
    assert "robot" in names or "link_0" in names
    scale = re.search(r"force scale 1 N = ([0-9.e-]+) m", (out / "report.md").read_text()).group(1)
    for key in ("W_e_d", "W_e"):
        assert f"{key} (1 N = {scale} m)" in names


def test_panda_report_uses_visual_meshes(panda_report):
    _, out, _ = panda_report
    md = (out / "report.md").read_text()
    assert "visual meshes" in md and "Base deflection q_f\\*" in md
    assert "support arm" in (out / "figures" / "vertex_torques.svg").read_text()


def test_verify_outputs_embedded(tiny_report):
    _, out, _ = tiny_report
    md = (out / "report.md").read_text()
    verify = dict(md_tables(md)["verify"][1:])
    assert verify["verdict"] == "FAILS-SIMULATION" and verify["closed-loop simulation"] == "FAILED"
    assert verify["max support slip"] == "3.25 mm" and verify["RMS tool-force error"] == "[1.5; 0.25; 0.75] N"
    assert verify["nonlinear statics (E) at every vertex"] == "passed"
    assert (out / "figures" / "verify_tracking.png").is_file() and "figures/verify_tracking.png" in md


def test_banner_shows_the_verify_verdict(tiny_report):
    """A plan that passed the linear check but failed ``verify --simulate``: the first block
    of both files is the FAILS-SIMULATION banner with the simulation's numbers, in units."""
    folder, out, _ = tiny_report
    rec = json.loads((folder / "solution.json").read_text())
    assert rec["verdict"]["status"] == "feasible"  # solution.json alone would say FEASIBLE
    md = (out / "report.md").read_text()
    first = md.split("\n## ", 1)[0]
    assert "> **VERDICT: FAILS-SIMULATION**" in first and "FEASIBLE**" not in first
    assert "max support slip 3.25 mm" in first and "RMS tool-force error [1.5; 0.25; 0.75] N" in first
    assert re.search(r"min slack -?\d+\.\d{3} N\b", first) and "peak |tau - mid| / tau_lim 0.875" in first
    assert "INPUT CHANGED since the solve: task file copy inputs/task.yaml was edited" in first
    html = (out / "report.html").read_text()
    banner = re.search(r'<div id="verdict" class="verdict (\w+) ([\w-]+)"><p class="status">([^<]+)</p>', html)
    assert banner.groups() == ("rejected", "fails-simulation", "VERDICT: FAILS-SIMULATION")
    assert html.index('id="verdict"') < html.index("<h2>")


def test_units_in_tables(report):
    folder, out, _ = report
    md = md_tables((out / "report.md").read_text())
    state = dict(md["state"][1:])
    assert "tau_a* (N m)" in state or "tau_a* (N)" in state
    assert any(k in state for k in ("q_f* (base deflection, rad)", "q_f* (base deflection, m)"))
    stiff = dict(md["stiffness"][1:])
    assert stiff["eigenvalues of K_e (re-analysis)"].endswith("N/m")
    assert all(re.search(r"\d (N|N m)$", row[3]) for row in md["vertices"][1:])
    assert all(re.search(r"\d (N|N m)$", v) for v in (row[1] for row in md["extent_ratios"][1:]))
    text = (out / "report.md").read_text()
    assert "pycollada" not in text and "trimesh cannot" not in text


def test_thesis_tables_have_header_rows(report):
    _, out, _ = report
    parts = html_parts((out / "report.html").read_text())
    for key, head in (("thesis", ["xi_e^d (m)", "f_e* (N)", "df_e^i (N)"]),
                      ("thesis_results", ["Time (s)", "xi_c (m)"])):
        assert parts.headers[key] == [0] * len(parts.tables[key][0])  # every cell of row 0 is a <th>, no other row
        assert parts.tables[key][0][:len(head)] == head
        assert all(nums(c).size for c in parts.tables[key][1])  # the data row holds numbers only


def test_solve_report_names_no_temporary_folder(panda_report):
    folder, out, _ = panda_report
    for name in ("report.md", "report.html"):
        text = (out / name).read_text()
        assert ".tmp-" not in text and str(folder) in text, name


def test_glb_has_base_skeleton_and_arm_meshes(panda_report):
    """The dual-Panda base chain has no visual geometry: the scene draws it as a skeleton
    (tubes), the arms as meshes, and the skeleton reaches down from the arms to the pedestal."""
    import trimesh

    _, out, _ = panda_report
    scene = trimesh.load(out / "scene.glb")
    names = list(scene.geometry)
    assert "robot" in names and any(n.startswith("link_") for n in names)


    def world_y(geom: str) -> np.ndarray:  # glTF Y-up: y is the world's height
        node = scene.graph.geometry_nodes[geom][0]
        return trimesh.transform_points(scene.geometry[geom].vertices, scene.graph[node][0])[:, 1]

    tubes = np.concatenate([world_y(n) for n in names if n.startswith("link_")])
    assert tubes.min() < world_y("robot").min() - 0.05  # the base skeleton reaches below the arm meshes


def _listing(path: Path) -> list:
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


@pytest.mark.parametrize("case, key", [("missing", "solution.json"), ("old", "format_version"), ("urdf", "inputs.urdf")])
def test_bad_input_exits_2_and_writes_nothing(tiny_report, tmp_path, case, key):
    folder = tmp_path / "sol"
    if case == "missing":
        folder.mkdir()
    else:
        shutil.copytree(tiny_report[0], folder)
        rec = json.loads((folder / "solution.json").read_text())
        if case == "old":
            rec["format_version"] = 0
        (folder / "solution.json").write_text(json.dumps(rec))
        if case == "urdf":
            (folder / "inputs" / "robot.urdf").unlink()
    before = _listing(tmp_path)
    result = CliRunner().invoke(cli, ["report", str(folder), "-q"])  # -q after the subcommand too
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and key in lines[0] and str(folder) in lines[0]
    assert "Traceback" not in result.output
    assert _listing(tmp_path) == before


def test_existing_report_needs_overwrite(tiny_report):
    _, out, _ = tiny_report
    stamp = (out / "report.html").stat().st_mtime_ns
    result = CliRunner().invoke(cli, ["-q", "report", str(tiny_report[0]), "--out", str(out)])
    assert result.exit_code == 2 and "--overwrite" in result.output
    assert (out / "report.html").stat().st_mtime_ns == stamp
    assert not [p for p in out.parent.iterdir() if ".tmp-" in p.name or "stage" in p.name]


def test_friction_and_6d_figures_build():
    """Paths the reference fixtures do not take: the friction-cone bars and 6D sections."""
    from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces
    from wrenchplan.report.figures_polytopes import figure_sections
    from wrenchplan.report.figures_vertices import figure_vertex_contact

    fc = np.array([[10.0, 1.0, 0.5], [12.0, -2.0, 3.0]])
    from wrenchplan.contacts import FrictionContact, UnilateralContact

    contact = FrictionContact(3, np.array([1.0, 0.0, 0.0]), mu=0.3)
    fig = figure_vertex_contact(fc, fc[0], contact, 2.0, {"vertex": 1, "kind": "contact", "constraint": "friction cone"})
    assert "frictional point contact" in fig.axes[0].get_title()
    fig = figure_vertex_contact(fc, fc[0], UnilateralContact(3, np.array([1.0, 0.0, 0.0])), 2.0, {})
    assert "unilateral" in fig.axes[0].get_title()
    sets = {k: polytope_from_halfspaces(*box_halfspaces(-h * np.ones(6), h * np.ones(6)), k)
            for k, h in (("W_e_d", 1.0), ("W_e_tau", 3.0), ("W_e", 2.0))}
    fig = figure_sections(sets, [("$f_e^*$", np.zeros(6))], "6D")
    assert len([ax for ax in fig.axes if ax.get_xlabel()]) == 6
    assert {ax.get_xlabel() for ax in fig.axes} >= {"$f_x$ [N]", "$m_x$ [N m]"}


def test_configuration_panels_share_scale_and_limits(tiny_report):
    """The optimized and unoptimized panels use one force-arrow scale and the same axis limits."""
    from wrenchplan.io.plan_file import load_plan
    from wrenchplan.report.configuration_section import ARROW_LENGTH, arrow_scale
    from wrenchplan.io.robot_geometry import load_robot_geometry
    from wrenchplan.report.robot_render import figure_configuration

    stored = load_plan(tiny_report[0])
    rec = stored.record
    k, top = arrow_scale(stored.task, [rec["f_c"], rec["unoptimized"]["f_c"]])
    forces = [stored.task.wrench_set.nominal[:3], rec["f_c"][:3], rec["unoptimized"]["f_c"][:3]]
    assert top == pytest.approx(max(np.linalg.norm(f) for f in forces)) and k * top == pytest.approx(ARROW_LENGTH)
    geo = load_robot_geometry(stored.model)
    q0 = np.array(rec["q"])
    q1 = np.array(rec["unoptimized"]["q"]) + 0.2  # a state that reaches elsewhere
    panels = [{"title": "a", "q": q0, "arrows": [(np.zeros(3), np.array([0, 0, 2.0]), "r", "up")]},
              {"title": "b", "q": q1}]
    fig = figure_configuration(geo, panels, [], "t")
    limits = [(ax.get_xlim(), ax.get_ylim(), ax.get_zlim()) for ax in fig.axes if hasattr(ax, "get_zlim")]
    assert len(limits) == 2 and np.allclose(limits[0], limits[1])
    assert limits[0][2][1] >= 2.0  # the long arrow of panel a sets panel b's z-limit too


def test_section_that_misses_the_desired_set_says_so():
    import matplotlib.pyplot as plt

    from wrenchplan.statics.polytope import box_halfspaces, polytope_from_halfspaces
    from wrenchplan.report.figures_polytopes import figure_sections
    from wrenchplan.report.polytope_draw import NOT_CUT

    sets = {k: polytope_from_halfspaces(*box_halfspaces(-h * np.ones(3), h * np.ones(3)), k)
            for k, h in (("W_e_d", 1.0), ("W_e", 2.0))}
    fig = figure_sections(sets, [("inside", np.zeros(3)), ("above", np.array([0.0, 0.0, 1.5]))], "t")
    texts = [[t.get_text() for t in ax.texts] for ax in fig.axes if ax.get_title()]
    assert not any(texts[:3])  # the planes through the centre cut W_e^d: drawn
    assert [t for t in texts[3] if t.startswith(NOT_CUT)] and not texts[4] and not texts[5]  # z = 1.5: only xy misses
    assert not fig.axes[3].patches and fig.axes[4].patches  # nothing filled where W_e^d is not cut
    plt.close(fig)
