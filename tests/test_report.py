"""``wrenchplan report``: the report builds for a dual-Panda reference task and the tiny robot,
every figure it references exists, its tables hold the numbers of ``solution.json``, and bad
input exits 2 without writing anything.

The dual-Panda plan is thesis Table 3.2 scenario I (``tasks/bilateral_I.yaml``) solved with
a small evaluation budget (the full budget takes ~50 s; the report does not depend on it).
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import time
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.main import cli
from wrenchplan.io.solution_file import write_plan
from wrenchplan.solve import solve_file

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
    (folder / "verify" / "verify.json").write_text(json.dumps({"verdict": "pass", "max_error": 0.25, "nested": {"x": 1}}))
    shutil.copy(_probe_png(base), folder / "verify" / "tracking.png")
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

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._key = a.get("id")
            self.tables[self._key] = []
        elif tag == "tr" and self._key:
            self.tables[self._key].append([])
        elif tag in ("td", "th") and self._key:
            self._cell = ""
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
    assert not re.search(r"<script|<link|@import|https?://|src=\"(?!data:)", html), "report.html must be self-contained"


def test_tables_hold_solution_numbers(report):
    folder, out, _ = report
    rec = json.loads((folder / "solution.json").read_text())
    md = md_tables((out / "report.md").read_text())
    # HTML and Markdown hold the same tables
    assert html_parts((out / "report.html").read_text()).tables == md
    task, head, res = md["thesis"][1], md["thesis"][2], md["thesis"][3]
    assert head[1:3] == ["Time (s)", "xi_c (m)"] and head[3].startswith("vec(K_a*)")
    f0 = np.array(rec["f_e_nominal"])
    V = np.array(rec["wrench_vertices"])
    deltas = (V[1:] if rec["wrench_set_kind"] == "simplex" else V) - f0
    assert close(nums(task[1]), rec["task_pose"]["position"], 3)
    assert close(nums(task[2]), f0, 2)
    assert close(nums(task[3]), deltas, 2)
    assert close(nums(res[1]), rec["timings"]["total"], 2)
    assert close(nums(res[2]), rec["contact"]["point"], 3)
    assert close(nums(res[3]), np.diag(rec["K_a"]), 2)
    summary = dict(md["summary"][1:])
    assert summary["verdict"] == rec["verdict"].upper()
    assert close(nums(summary["feasibility margin (min slack)"]), rec["min_slack"], 3)
    b = rec["binding"]
    assert summary["binding constraint"] == f"{b['constraint']} at vertex {b['vertex']} ({b['kind']})"
    solve = dict(md["solve"][1:])
    for stage, t in rec["timings"].items():
        assert close(nums(solve[f"time: {stage}"]), t, 2)
    for key, n in rec["evaluations"].items():
        assert solve[f"evaluations: {key}"] == str(n)
    for row, v in zip(md["vertices"][1:], rec["check"]["vertices"]):
        assert int(row[0]) == v["vertex"] and close(nums(row[1]), v["f_e"], 2) and close(nums(row[3]), v["min_slack"], 3)
    vols = {(r[0], r[1]): r[2] for r in md["volumes"][1:]}
    for label, r in (("optimized", rec), ("unoptimized", rec["unoptimized"])):
        for key, s in r["check"]["polytopes"]["sets"].items():
            assert float(vols[(label, key)]) == pytest.approx(s["volume"], rel=1e-5)
    state = dict(md["state"][1:])
    assert close(nums(state["q_f* (base deflection)"]), rec["q_f"], 4)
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


def test_tiny_report_builds_in_time(tiny_report):
    assert tiny_report[2] < 30, f"wrenchplan report took {tiny_report[2]:.1f} s"


def test_verify_outputs_embedded(tiny_report):
    _, out, _ = tiny_report
    md = (out / "report.md").read_text()
    verify = dict(md_tables(md)["verify"][1:])
    assert verify == {"verdict": "pass", "max_error": "0.25"}
    assert (out / "figures" / "verify_tracking.png").is_file() and "figures/verify_tracking.png" in md


def _listing(path: Path) -> list:
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


@pytest.mark.parametrize("case, key", [("missing", "solution.json"), ("old", "format_version"), ("urdf", "urdf")])
def test_bad_input_exits_2_and_writes_nothing(tiny_report, tmp_path, case, key):
    folder = tmp_path / "sol"
    folder.mkdir()
    rec = json.loads((tiny_report[0] / "solution.json").read_text())
    if case == "old":
        rec["format_version"] = 0
    if case == "urdf":
        rec["urdf"] = str(tmp_path / "gone.urdf")
    if case != "missing":
        (folder / "solution.json").write_text(json.dumps(rec))
    before = _listing(tmp_path)
    result = CliRunner().invoke(cli, ["-q", "report", str(folder)])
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
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".report.tmp")]


def test_friction_and_6d_figures_build():
    """Paths the reference fixtures do not take: the friction-cone bars and 6D sections."""
    from wrenchplan.polytope import box_halfspaces, polytope_from_halfspaces
    from wrenchplan.report.figures_polytopes import figure_sections
    from wrenchplan.report.figures_vertices import figure_vertex_contact

    fc = np.array([[10.0, 1.0, 0.5], [12.0, -2.0, 3.0]])
    contact = {"type": "friction", "mu": 0.3, "normal": [1.0, 0.0, 0.0]}
    fig = figure_vertex_contact(fc, fc[0], contact, 2.0, {"vertex": 1, "kind": "contact", "constraint": "friction cone"})
    assert "friction cone" in fig.axes[0].get_title()
    sets = {k: polytope_from_halfspaces(*box_halfspaces(-h * np.ones(6), h * np.ones(6)), k)
            for k, h in (("W_e_d", 1.0), ("W_e_tau", 3.0), ("W_e", 2.0))}
    fig = figure_sections(sets, [("$f_e^*$", np.zeros(6))], "6D")
    assert len([ax for ax in fig.axes if ax.get_xlabel()]) == 6
    assert {ax.get_xlabel() for ax in fig.axes} >= {"$f_x$ [N]", "$m_x$ [N m]"}



def test_write_is_atomic(tmp_path):
    """A failure while writing leaves neither a partial report nor the temporary folder."""
    from wrenchplan.report.build import write_files

    out = tmp_path / "sol"
    out.mkdir()
    (out / "report.md").write_text("old")
    with pytest.raises(TypeError):
        write_files({"report.md": b"new", "figures/a.png": None}, out)
    assert (out / "report.md").read_text() == "old" and _listing(out) == ["report.md"]
    new = tmp_path / "fresh"
    with pytest.raises(TypeError):
        write_files({"report.html": b"x", "scene.glb": None}, new)
    assert not new.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["sol"]
    written = write_files({"report.md": b"new", "figures/a.png": b"png"}, out)
    assert (out / "report.md").read_text() == "new" and written == [out / "figures/a.png", out / "report.md"]
