"""``wrenchplan check-polytope`` (wrenchplan/cli/check_polytope.py) on the tiny robot."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
import yaml
from click.testing import CliRunner

from wrenchplan.io.ownership import MARKER
from wrenchplan.api import check_files
from wrenchplan.cli.main import cli
from wrenchplan.io.results import check_summary

from conftest import ROBOTS, TINY_STATE as STATE, TINY_TASK


def write_yaml(path, data):
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def task_variant(tmp_path, name="task.yaml", **contact):
    data = yaml.safe_load(TINY_TASK.read_text())
    data["robot"] = str(ROBOTS / "tiny.yaml")
    data["contact"].update(contact)
    return write_yaml(tmp_path / name, data)


@pytest.fixture
def state_file(tmp_path):
    return write_yaml(tmp_path / "state.yaml", STATE)


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_feasible_exit_0_and_json_matches_library(tmp_path, state_file):
    out = tmp_path / "out"
    res = run("check-polytope", TINY_TASK, state_file, "--out", out)
    assert res.exit_code == 0, res.output
    assert "FEASIBLE" in res.output
    data = json.loads((out / "check.json").read_text())
    lib = check_summary(check_files(TINY_TASK, state_file))
    assert data["feasible"] is True and data["verdict"]["status"] == "feasible"
    assert data["min_slack"] == pytest.approx(lib["min_slack"], abs=1e-12)
    assert data["binding"] == json.loads(json.dumps(lib["binding"]))
    np.testing.assert_allclose(data["K_e"], lib["K_e"], rtol=1e-12)
    assert data["constraints"]["names"] == list(lib["constraints"]["names"])
    assert len(data["vertices"]) == len(lib["vertices"]) == 8
    for row, ref in zip(data["vertices"], lib["vertices"]):
        np.testing.assert_allclose(row["f_e"], ref["f_e"], atol=0)
        np.testing.assert_allclose(row["tau_a"], ref["tau_a"], atol=1e-12)
        np.testing.assert_allclose(row["f_c"], ref["f_c"], atol=1e-12)
        assert list(row["slacks"]) == list(ref["slacks"])
        np.testing.assert_allclose(list(row["slacks"].values()), list(ref["slacks"].values()), atol=1e-12)
    for key, s in lib["polytopes"]["sets"].items():
        assert data["polytopes"]["sets"][key]["volume"] == pytest.approx(s["volume"], rel=1e-12)
    # the hand value of the binding slack (test_tiny_hand derives gamma)
    a, b = 2000.0 + 300.0, 600.0
    c = (b / 100 - a / 100) / (a ** 2 / 100 + b ** 2 / 100)
    gamma = 1 + 2000.0 * c
    assert data["min_slack"] == pytest.approx(50.0 - 10.0 - 5.0 * gamma, abs=1e-9)
    assert data["binding"]["constraint"] == "f_c[fx] lower"


def test_meshes_load_back_watertight(tmp_path, state_file):
    out = tmp_path / "out"
    res = run("check-polytope", TINY_TASK, state_file, "--out", out)
    assert res.exit_code == 0, res.output
    data = json.loads((out / "check.json").read_text())
    sets = data["polytopes"]["sets"]
    expected = {f"{k}.{fmt}" for k in ("W_e_d", "W_e_tau", "W_e_c", "W_e") for fmt in ("ply", "stl", "glb")}
    assert set(data["meshes"]) == expected
    assert {p.name for p in out.iterdir()} == expected | {"check.json", MARKER}
    for name in data["meshes"]:
        mesh = trimesh.load(out / name, force="mesh")
        assert mesh.is_watertight, name
        assert mesh.is_winding_consistent, name
        key = name.rsplit(".", 1)[0]
        assert mesh.volume == pytest.approx(sets[key]["volume"], rel=1e-6), name  # > 0: outward faces
        np.testing.assert_allclose(mesh.bounds, [sets[key]["min"], sets[key]["max"]], atol=1e-6)


def test_formats_option(tmp_path, state_file):
    out = tmp_path / "out"
    res = run("check-polytope", TINY_TASK, state_file, "--out", out, "--formats", "stl")
    assert res.exit_code == 0, res.output
    assert sorted(p.suffix for p in out.iterdir() if p.name != MARKER) == [".json"] + [".stl"] * 4
    res = run("check-polytope", TINY_TASK, state_file, "--out", tmp_path / "o2", "--formats", "obj")
    assert res.exit_code == 2
    assert not (tmp_path / "o2").exists()


def test_infeasible_exit_1(tmp_path, state_file):
    task = task_variant(tmp_path, alpha=5.0)  # |f_c_x| ~ 8..12 N > 5 N at every vertex
    out = tmp_path / "out"
    res = run("check-polytope", task, state_file, "--out", out)
    assert res.exit_code == 1, res.output
    assert "INFEASIBLE" in res.output
    data = json.loads((out / "check.json").read_text())
    assert data["feasible"] is False
    viol = {(v["vertex"], v["constraint"]) for v in data["violations"]}
    assert viol == {(i, "f_c[fx] lower") for i in range(8)}
    assert data["min_slack_by_kind"]["torque"] > 0 > data["min_slack_by_kind"]["contact"]


def test_no_contact(tmp_path, state_file):
    task = task_variant(tmp_path, alpha=5.0)
    out = tmp_path / "out"
    res = run("check-polytope", task, state_file, "--out", out, "--no-contact")
    assert res.exit_code == 0, res.output  # only the contact was violated
    data = json.loads((out / "check.json").read_text())
    assert data["with_contact"] is False
    assert not any(n.startswith("f_c") for n in data["constraints"]["names"])
    assert "W_e_c" not in data["polytopes"]["sets"]
    assert not (out / "W_e_c.ply").exists()
    # without the support, the right arm alone carries f_e: tau[r_x] = f_e_x
    for row in data["vertices"]:
        assert row["tau_a"][3] == pytest.approx(row["f_e"][0], abs=1e-9)
        assert row["tau_a"][0] == pytest.approx(-10.0, abs=1e-9)  # left arm unchanged


def test_friction_contact_and_json_flag(tmp_path, state_file):
    data = yaml.safe_load(TINY_TASK.read_text())
    data["robot"] = str(ROBOTS / "tiny.yaml")
    data["contact"] = {"type": "friction", "mu": 0.5, "pyramid_facets": 6}
    task = write_yaml(tmp_path / "fr.yaml", data)
    res = run("check-polytope", task, state_file, "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["constraints"]["names"][-1] == "friction cone"
    assert out["polytopes"]["friction_cone_in_volumes"] == "inscribed pyramid, 6 facets"
    # exact cone slack: mu f_n - |f_t| with f_c = (-10 - gamma df_x, 0, 0), n = (-1, 0, 0)
    for row in out["vertices"]:
        fc = np.array(row["f_c"])
        assert row["slacks"]["friction cone"] == pytest.approx(0.5 * -fc[0], abs=1e-9)


def test_state_by_joint_name(tmp_path):
    named = dict(STATE)
    named["q"] = {n: 0.0 for n in ("flex_x", "l_x", "l_y", "l_z", "r_x", "r_y", "r_z")}
    named["tau_a"] = dict(zip(("l_x", "l_y", "l_z", "r_x", "r_y", "r_z"), STATE["tau_a"]))
    s = write_yaml(tmp_path / "named.yaml", named)
    ref = write_yaml(tmp_path / "list.yaml", STATE)
    a = run("check-polytope", TINY_TASK, s, "--json")
    b = run("check-polytope", TINY_TASK, ref, "--json")
    assert a.exit_code == b.exit_code == 0
    assert json.loads(a.stdout)["vertices"] == json.loads(b.stdout)["vertices"]


def test_refuses_to_overwrite(tmp_path, state_file):
    out = tmp_path / "out"
    assert run("check-polytope", TINY_TASK, state_file, "--out", out).exit_code == 0
    before = (out / "check.json").read_text()
    res = run("check-polytope", TINY_TASK, state_file, "--out", out, "--no-contact")
    assert res.exit_code == 2
    assert res.output.strip().startswith("Error:") and "--overwrite" in res.output
    assert str(out) in res.output
    assert (out / "check.json").read_text() == before
    res = run("check-polytope", TINY_TASK, state_file, "--out", out, "--no-contact", "--overwrite")
    assert res.exit_code == 0
    assert json.loads((out / "check.json").read_text())["with_contact"] is False
    assert not (out / "W_e_c.ply").exists()  # the old directory was replaced, not merged
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp leftovers
