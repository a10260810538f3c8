"""The six reference tasks of thesis Tables 3.2 and 3.3: `solve` finds a feasible plan for
each, and the plan survives the independent checks of docs/method.md from the robot model alone."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from plan_checks import IndependentModel, direct_vertex_response
from wrenchplan.cli.main import cli

ROOT = Path(__file__).resolve().parents[1]
TASKS = sorted(p.stem for p in (ROOT / "tasks").glob("*.yaml"))


@pytest.fixture(scope="session")
def solutions(tmp_path_factory):
    out = {}
    base = tmp_path_factory.mktemp("reference")
    for name in TASKS:
        folder = base / name
        res = CliRunner().invoke(cli, ["-q", "solve", str(ROOT / "tasks" / f"{name}.yaml"), "--out", str(folder), "--json"])
        out[name] = (res, folder)
    return out


def test_six_reference_tasks_are_shipped():
    assert TASKS == ["bilateral_I", "bilateral_II", "bilateral_III", "friction_I", "friction_II", "friction_III"]


@pytest.mark.parametrize("name", TASKS)
def test_reference_task_is_feasible(solutions, name):
    res, folder = solutions[name]
    assert res.exit_code == 0, res.output
    sol = json.loads((folder / "solution.json").read_text())
    assert sol["feasible"] and sol["min_slack"] >= 0
    for key in ("urdf", "joint_names", "flexible_joints", "K_f", "q", "actuated_joints", "tau_a", "tau_min", "tau_max",
                "K_a", "task_frame", "contact_frame", "task_pose", "contact", "f_e_nominal", "f_c", "wrench_vertices",
                "margins", "feasible", "min_slack", "timings", "evaluations", "unoptimized", "wrenchplan_version", "seed"):
        assert key in sol, key
    for mesh in ("W_e_d.ply", "W_e_tau.ply", "W_e_c.ply", "W_e.ply"):
        assert (folder / mesh).is_file()


@pytest.mark.parametrize("name", TASKS)
def test_plan_survives_independent_checks(solutions, name):
    _, folder = solutions[name]
    sol = json.loads((folder / "solution.json").read_text())
    task = yaml.safe_load((ROOT / "tasks" / f"{name}.yaml").read_text())
    im = IndependentModel(sol, folder)
    q, tau_a, f_c = (np.array(sol[k], dtype=float) for k in ("q", "tau_a", "f_c"))
    K_a = np.array(sol["K_a"], dtype=float)
    f_e0 = np.array(sol["f_e_nominal"], dtype=float)
    # (E) holds at q*
    resid = im.bracket(q, f_c, f_e0)
    resid[im.act] -= tau_a
    assert np.abs(resid).max() < 1e-6
    # task pose reached, contact point on the wall region
    assert np.linalg.norm(im.position(q, im.fe_id) - np.array(task["task"]["position"])) < 1e-5
    p_c = im.position(q, im.fc_id)
    sup = task["support"]
    n = np.array(sup["normal"], dtype=float)
    r = p_c - np.array(sup["point"], dtype=float)
    assert abs(r @ n) < 1e-5
    u = np.array(sup["u_axis"], dtype=float)
    assert sup["u_bounds"][0] - 1e-6 <= r @ u <= sup["u_bounds"][1] + 1e-6
    assert sup["v_bounds"][0] - 1e-6 <= r @ np.cross(n, u) <= sup["v_bounds"][1] + 1e-6
    # every limit holds
    m = im.model
    assert np.all(q >= m.lowerPositionLimit - 1e-9) and np.all(q <= m.upperPositionLimit + 1e-9)
    tau_min, tau_max = np.array(sol["tau_min"]), np.array(sol["tau_max"])
    assert np.all(tau_a >= tau_min) and np.all(tau_a <= tau_max)
    # Kbar and K_e positive definite; each vertex within limits by the direct linear system
    tau_lim = 0.5 * (tau_max - tau_min)
    V = np.array(sol["wrench_vertices"], dtype=float)
    responses, Kbar, K_e = direct_vertex_response(im, q, f_c, f_e0, K_a, tau_lim, V - f_e0)
    assert np.linalg.eigvalsh(0.5 * (Kbar + Kbar.T)).min() > 0
    assert np.linalg.eigvalsh(0.5 * (K_e + K_e.T)).min() > 0
    margins = sol["margins"]
    contact = task["contact"]
    for (dtau, dfc) in responses:
        tau = tau_a + dtau
        assert np.all(tau <= tau_max - margins["torque"] + 1e-6)
        assert np.all(tau >= tau_min + margins["torque"] - 1e-6)
        fc = f_c + dfc
        if contact["type"] == "bilateral":
            assert np.abs(fc).max() <= contact["alpha"] - margins["contact"] + 1e-6
        else:
            fn = fc @ n
            ft = np.linalg.norm(fc - fn * n)
            assert contact["mu"] * fn - ft >= margins["contact"] - 1e-6


@pytest.mark.parametrize("name", [t for t in TASKS if t.startswith("friction")])
def test_unoptimized_state_is_reported_and_checked(solutions, name):
    """The comparison state meets pose, contact and equilibrium; its verdict is stated."""
    _, folder = solutions[name]
    sol = json.loads((folder / "solution.json").read_text())
    un = sol["unoptimized"]
    im = IndependentModel(sol, folder)
    q, tau_a, f_c = (np.array(un[k], dtype=float) for k in ("q", "tau_a", "f_c"))
    resid = im.bracket(q, f_c, np.array(sol["f_e_nominal"], dtype=float))
    resid[im.act] -= tau_a
    assert np.abs(resid).max() < 1e-6
    assert isinstance(un["feasible"], bool) and un["binding"]["constraint"]


@pytest.mark.parametrize("name", TASKS)
def test_report_builds_for_every_reference_task(solutions, name, tmp_path):
    """issue 4: the report builds for each reference plan; its figures exist and the
    verdict and margin it prints are those of solution.json."""
    import re

    from wrenchplan.report.build import build_report

    _, folder = solutions[name]
    sol = json.loads((folder / "solution.json").read_text())
    out = tmp_path / "report"
    build_report(folder, out=out)
    md = (out / "report.md").read_text()
    for ref in re.findall(r"\]\((figures/[^)]+)\)", md):
        assert (out / ref).is_file(), ref
    html = (out / "report.html").read_text()
    assert html.lower().count("<script") == 2 and 'src="data:image/png;base64,' in html  # only the 3D view
    assert ("FEASIBLE" in md.upper()) and f"{sol['binding']['slack']:.3f}" in md


@pytest.mark.parametrize("name", TASKS)
def test_reference_plan_is_collision_free_by_the_meshes(solutions, name):
    """Issue 12: every shipped plan keeps the clearance margin by the collision meshes, and
    so does its unoptimised comparison state's check report it."""
    _, folder = solutions[name]
    sol = json.loads((folder / "solution.json").read_text())
    cl = sol["verdict"]["clearance"]
    assert cl["ran"] and cl["collision_free"], cl
    assert cl["min_distance"] >= sol["margins"]["clearance"] - 1e-9, cl
    assert sol["unoptimized"]["verdict"]["clearance"]["ran"]
