"""A 6-row grip on a bar with a 6-D task wrench set (thesis pipe-grasping scenarios)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from plan_checks import IndependentModel, direct_vertex_response
from wrenchplan.cli.main import cli

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "tasks" / "extra" / "pipe_grasp_6d.yaml"


@pytest.fixture(scope="module")
def pipe(tmp_path_factory):
    out = tmp_path_factory.mktemp("pipe") / "o"
    res = CliRunner().invoke(cli, ["-q", "solve", str(TASK), "--out", str(out)])
    return res, out


def test_pipe_grasp_solves_and_holds_on_the_bar(pipe):
    res, out = pipe
    assert res.exit_code == 0, res.output
    sol = json.loads((out / "solution.json").read_text())
    assert sol["contact"]["rows"] == 6 and sol["task_rows"] == 6
    assert len(sol["wrench_vertices"]) == 64
    im = IndependentModel(sol, out)
    q = np.array(sol["q"])
    p = im.position(q, im.fc_id)
    a, b = np.array([-0.6, -0.3, 1.45]), np.array([-0.6, 0.3, 1.45])
    t = (p - a) @ (b - a) / ((b - a) @ (b - a))
    assert -1e-9 <= t <= 1 + 1e-9
    assert np.linalg.norm(p - (a + t * (b - a))) < 1e-5
    # every vertex inside the moment and force boxes of the grip, by the direct linear system
    K_a = np.array(sol["K_a"])
    tau_lim = 0.5 * (np.array(sol["tau_max"]) - np.array(sol["tau_min"]))
    f_c, f_e0 = np.array(sol["f_c"]), np.array(sol["f_e_nominal"])
    V = np.array(sol["wrench_vertices"])
    responses, _, K_e = direct_vertex_response(im, q, f_c, f_e0, K_a, tau_lim, V - f_e0)
    assert np.linalg.eigvalsh(0.5 * (K_e + K_e.T)).min() > 0
    bound = np.array([70.0] * 3 + [8.0] * 3) - sol["margins"]["contact"]
    for _, dfc in responses:
        assert np.all(np.abs(f_c + dfc) <= bound + 1e-6)


def test_pipe_meshes_are_force_and_moment_sections(pipe):
    _, out = pipe
    for name in ("W_e_d", "W_e_tau", "W_e_c", "W_e"):
        for part in ("force", "moment"):
            assert (out / f"{name}_{part}.ply").is_file()


def test_check_polytope_6d_without_contact(pipe):
    _, out = pipe
    with_c = CliRunner().invoke(cli, ["check-polytope", str(TASK), str(out / "solution.json"), "--json"])
    without = CliRunner().invoke(cli, ["check-polytope", str(TASK), str(out / "solution.json"), "--json", "--no-contact"])
    a, b = json.loads(with_c.output), json.loads(without.output)
    assert a["feasible"] and a["with_contact"] and not b["with_contact"]
    assert any(n.startswith("f_c[m") for n in a["constraints"]["names"])
    assert not any(n.startswith("f_c") for n in b["constraints"]["names"])
    # without the support, W_e is W_e^tau, and the torque map differs from the held one
    sets = b["polytopes"]["sets"]
    assert "W_e_c" not in sets and sets["W_e"]["volume"] == pytest.approx(sets["W_e_tau"]["volume"])
    ta = np.array([r["tau_a"] for r in a["vertices"]])
    tb = np.array([r["tau_a"] for r in b["vertices"]])
    assert np.abs(ta - tb).max() > 1e-3
