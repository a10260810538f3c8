"""``wrenchplan verify`` (wrenchplan/cli/verify.py, verify/run.py, io/verify_output.py)."""

from __future__ import annotations

import json
import logging
import shutil
from dataclasses import replace

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.io.ownership import MARKER
from wrenchplan.api import load_task
from wrenchplan.cli.main import cli
from wrenchplan.contacts import UnilateralContact
from wrenchplan.errors import InputError
from wrenchplan.io.results import jsonable
from wrenchplan.io.solution_file import write_plan
from wrenchplan.api import solve_file
from wrenchplan.state import State
from wrenchplan.verdict import Verdict
from wrenchplan.verification.plan import VerifyPlan
from wrenchplan.api import verify as verify_solution
from wrenchplan.verification.run import check_nonlinear, simulate_plan, verify_plan

from conftest import ROOT, TINY_STATE, TINY_TASK


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def solved(tmp_path_factory, task, name):
    folder = tmp_path_factory.mktemp(name) / "plan"
    folder.mkdir()
    write_plan(solve_file(task), folder, ["ply"])
    return folder


@pytest.fixture(scope="module")
def tiny_plan(tmp_path_factory):
    return solved(tmp_path_factory, TINY_TASK, "tiny")


@pytest.fixture
def plan(tiny_plan, tmp_path):
    """A fresh copy of the tiny plan (outputs go inside it by default)."""
    return shutil.copytree(tiny_plan, tmp_path / "plan")


def test_verified_plan_exit_0_and_json_matches_library(plan):
    res = run("verify", plan, "--samples", "4")
    assert res.exit_code == 0, res.output
    assert "VERIFIED" in res.output
    data = json.loads((plan / "verify" / "verify.json").read_text())
    assert data["verdict"]["status"] == "verified" and data["verdict"]["accepted"] and data["reasons"] == []
    labels = [p["label"] for p in data["nonlinear"]["points"]]
    assert labels == [f"vertex {i}" for i in range(8)] + [f"sample {i}" for i in range(4)]
    lib = verify_solution(plan, samples=4)
    assert data["nonlinear"]["min_slack"] == pytest.approx(min(p.min_slack for p in lib.nonlinear.points), abs=1e-9)
    assert all(p["converged"] for p in data["nonlinear"]["points"])
    assert (plan / "verify" / "nonlinear.png").stat().st_size > 1000
    np.testing.assert_allclose(lib.nonlinear.points[-1].f_e, data["nonlinear"]["points"][-1]["f_e"])  # seeded
    # the one decision: the verdict stored by the solve, joined with this verification
    stored = Verdict.from_dict(json.loads((plan / "solution.json").read_text())["verdict"])
    assert stored.status == "feasible"
    assert data["verdict"] == jsonable(stored.with_verification(nonlinear=lib.nonlinear.record()).to_dict())
    assert data["verdict"]["nonlinear"]["unit"] in ("N", "N m") and data["verdict"]["nonlinear"]["failures"] == []
    # the two linear minimum slacks are labelled
    assert data["linear_check"]["label"] == "linear check with wrench ball and margins"
    assert data["nonlinear"]["linear_prediction"]["label"].startswith("linear prediction at the same points")
    assert "linear check with wrench ball and margins" in res.output and "linear prediction at the same" in res.output


def test_simulate_writes_time_series_figures_and_summary(plan, tmp_path):
    out = tmp_path / "v"
    res = run("verify", plan, "--simulate", "--out", out, "--json", "--no-drilling")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    sim = data["simulation"]
    assert sim["passed"] and sim["max_slip_mm"] == 0.0 and sim["peak_torque_utilization"] < 1.0
    assert max(sim["rms_error"]) < 0.05 and sim["error_units"] == ["N"] * 3
    assert sim["settings"]["dt_s"] == 1e-3 and "Euler" in sim["settings"]["integrator"]
    dyn = data["verdict"]["dynamic"]
    assert data["verdict"]["status"] == "verified" and dyn["passed"] and dyn["ran"]
    assert dyn["rms_error"] == pytest.approx(sim["rms_error"]) and dyn["max_slip_mm"] == sim["max_slip_mm"]
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    for col in ("t", "f_e_x", "f_d_z", "f_c_y", "friction_ratio", "slip_mm", "tau_normalized_r_x", "q_f_flex_x"):
        assert col in header
    npz = np.load(out / "timeseries.npz")
    assert npz["f_e"].shape == npz["f_d"].shape
    assert npz["t"][-1] == pytest.approx(sim["simulated_time_s"] - 1e-3, abs=0.011)
    for png in ("tracking.png", "contact.png", "torques.png", "base.png"):
        assert (out / png).stat().st_size > 1000
    assert sorted(data["files"]) == sorted(p.name for p in out.iterdir() if p.name != MARKER)


def test_refuses_to_overwrite(plan):
    assert run("verify", plan).exit_code == 0
    res = run("verify", plan)
    assert res.exit_code == 2 and "--overwrite" in res.output
    assert run("verify", plan, "--overwrite").exit_code == 0


def test_fails_nonlinear_names_the_point(plan, tmp_path):
    """The same plan against a task whose support box is tighter than its contact forces."""
    copy = plan / "inputs" / "task.yaml"
    task = yaml.safe_load(copy.read_text())
    task["contact"]["alpha"] = 0.9
    copy.write_text(yaml.safe_dump(task))
    res = run("verify", plan, "--json")
    assert res.exit_code == 1, res.output
    data = json.loads(res.stdout)
    assert data["verdict"]["status"] == "fails-nonlinear" and not data["verdict"]["accepted"]
    assert data["verdict"]["nonlinear"]["failures"] and data["verdict"]["nonlinear"]["min_slack"] < 0
    assert any(r.startswith("vertex ") and "f_c[fz]" in r for r in data["reasons"])
    bad = [p for p in data["nonlinear"]["points"] if p["min_slack"] < 0]
    assert bad and all(p["slacks"]["f_c[fz] lower"] < 0 for p in bad)


def test_unstable_feedback_fails_simulation_exit_1(plan, tmp_path):
    """An integral gain far beyond the mechanical bandwidth destabilises the PI loop (3.30):
    the statics pass, the closed loop does not."""
    res = run("verify", plan, "--simulate", "--ki", "1000", "--no-drilling", "--no-figures", "--json")
    assert res.exit_code == 1, res.output
    data = json.loads(res.stdout)
    assert data["verdict"]["status"] == "fails-simulation" and data["nonlinear"]["passed"]
    assert any("torque limit exceeded" in r for r in data["reasons"])
    assert data["simulation"]["peak_torque_utilization"] > 1.0


@pytest.mark.parametrize("args, text", [
    (["--dt", "0"], "--dt"),
    (["--dt", "0.1"], "--dt"),
    (["--samples", "-1"], "--samples"),
    (["--ki", "-1"], "--ki"),
    (["--state", "best"], "--state"),
])
def test_bad_options_exit_2(plan, args, text):
    res = run("verify", plan, *args)
    assert res.exit_code == 2 and text in res.output


def test_bad_folder_and_missing_task_copy_exit_2(plan, tmp_path):
    res = run("verify", tmp_path / "nowhere")
    assert res.exit_code == 2 and "solution.json" in res.output
    (plan / "inputs" / "task.yaml").unlink()
    res = run("verify", plan)
    assert res.exit_code == 2 and "inputs.task" in res.output and "Traceback" not in res.output


def test_library_errors_name_keys_not_cli_flags(plan):
    """verify's library raises with neutral keys; only the CLI speaks of --samples / --state."""
    for kwargs, key in (({"samples": -1}, "samples"), ({"state": "best"}, "state")):
        with pytest.raises(InputError) as err:
            verify_solution(plan, **kwargs)
        assert err.value.key == key and "--" not in str(err.value)


def test_quiet_and_verbose_after_the_subcommand(plan, tmp_path):
    """`wrenchplan verify DIR -q` parses and silences the progress lines the default shows;
    `-v` adds detail."""
    seen = []

    class Grab(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())

    logger = logging.getLogger("wrenchplan")
    grab = Grab()
    logger.addHandler(grab)
    try:
        assert run("verify", plan, "--no-figures", "--out", tmp_path / "a").exit_code == 0
        assert any(m.startswith("verify: nonlinear statics") for m in seen)
        seen.clear()
        res = run("verify", plan, "--no-figures", "--out", tmp_path / "b", "-q")
        assert res.exit_code == 0, res.output
        assert not any(m.startswith("verify: ") for m in seen)
        assert run("verify", plan, "--no-figures", "--out", tmp_path / "c", "-v").exit_code == 0
        assert any(m.startswith("verify: nonlinear statics passed in") for m in seen)  # -v: detail
    finally:
        logger.removeHandler(grab)


def test_static_check_runs_when_the_simulation_cannot():
    """A contact kind the simulation has no model of (the frictionless unilateral contact):
    the static check still runs and is reported; the dynamic part did not pass, with the reason."""
    task, model = load_task(TINY_TASK)
    task = replace(task, contact=UnilateralContact(3, task.contact.normal))
    st = State(TINY_STATE["q"], TINY_STATE["tau_a"], TINY_STATE["f_c"], np.diag(TINY_STATE["K_a"]))
    plan = VerifyPlan.of_state(task, model, st)
    assert plan.verdict.accepted
    res = verify_plan(plan, simulate=True)
    assert res.simulation is None and "unilateral" in res.simulation_error
    assert len(res.nonlinear.points) == 8 and res.nonlinear.passed
    assert res.verdict.nonlinear["passed"]
    assert res.verdict.dynamic["passed"] is False and res.verdict.dynamic["ran"] is False
    assert res.verdict.status == "fails-simulation" and not res.verdict.accepted
    assert any("could not run" in r for r in res.reasons)


def test_unoptimized_state_goes_to_its_own_folder(plan):
    res = run("verify", plan, "--state", "unoptimized")
    assert res.exit_code == 0, res.output
    data = json.loads((plan / "verify_unoptimized" / "verify.json").read_text())
    assert data["state"] == "unoptimized"
    assert not (plan / "verify").exists()


# The friction_II plan written by `wrenchplan solve tasks/friction_II.yaml` (seed 0): the
# optimized state and the unoptimized one (thesis Sec. 3.7.1), kept here so that this test
# does not spend 8-15 s in the solver. K_a is diagonal.
OPTIMIZED = dict(
    q=[
        0.03844918341723277, 0.02837024220342325, 0.034396943955778816, 0.017517891342061415,
        0.44521487454389075, -0.1644204804489509, -0.03177727829850759, -1.2597552122325073,
        -0.38656591978935095, 1.6777644306183868, 0.4714758295055432, 0.4006923983038499,
        -0.2787547460227345, -0.4904170857898793, -2.044762707455474, 0.8158236712655416,
        2.1272935135983793, 0.304564929625711
    ],
    tau_a=[
        -5.74671002453203, -6.37365841570646, -7.210974053393274, 13.228872032058826, -1.187018507880732,
        5.186528042396477, -0.010595674066457629, 1.0766574985737356, -16.87520558243187, 5.299153441683965,
        24.25975696002918, 0.6957773616569234, 2.8424253025441586, -0.015834927925691862
    ],
    f_c=[-28.662817295008885, 0.3739564826907663, -0.38213103511873464],
    K_a=[
        148.88117653495854, 87.0000000000001, 139.94792205689885, 111.92789251341745, 39.22993176012087,
        14.285852619053882, 49.95930444136353, 87.00000000000006, 87.00000000000001, 87.0, 87.0000000000001,
        12.0, 12.0, 24.36669557566982
    ],
)
UNOPTIMIZED = dict(
    q=[
        0.004507736875253281, 0.0028153426033285813, 0.004059165714325785, 0.0025787162375140215,
        -6.305909126142929e-05, -0.1790501654619911, -0.0024409906968600654, -1.931163174613869,
        -0.005317666439527156, 1.5175487278931639, -0.0017785970455434029, -0.025090675331681894,
        0.006515446711624908, -0.033739514131978426, -1.6611214865407182, -0.03156084276498406,
        1.836842736841019, -6.022759318917453e-05
    ],
    tau_a=[
        -0.1898623750113401, -22.5281419910843, -0.3855473855350489, 23.551210477620447, 0.6175052181962878,
        3.3459637828229614, 0.004860622883349784, 0.66267665283869, -28.64867294791103, 0.6576017349611822,
        24.104883959051694, 0.7221810001257709, 4.443646072514584, -0.002653208960342481
    ],
    f_c=[-6.704026150557898, -0.00567909327195226, 0.009120212879042057],
    K_a=[
        301.37684051698466, 301.37684051698466, 301.37684051698466, 301.37684051698466, 41.569219381653056,
        41.569219381653056, 41.569219381653056, 301.37684051698466, 301.37684051698466, 301.37684051698466,
        301.37684051698466, 41.569219381653056, 41.569219381653056, 41.569219381653056
    ],
)


def friction_plan(state_name):
    task, model = load_task(ROOT / "tasks" / "friction_II.yaml")
    d = OPTIMIZED if state_name == "optimized" else UNOPTIMIZED
    st = State(d["q"], d["tau_a"], d["f_c"], np.diag(d["K_a"]))
    return VerifyPlan.of_state(task, model, st, state_name)


def test_friction_plan_holds_and_unoptimized_slips():
    """Thesis Fig. 3.25 on friction_II: the optimized plan tracks its wrenches without slip and
    within the torque limits; the unoptimized state, driven the same way, slips where its
    polytope check said the friction cone is left."""
    opt = friction_plan("optimized")
    assert opt.analysis.check.fits and check_nonlinear(opt).passed
    s = simulate_plan(opt).summary
    assert s.passed, s.problems
    assert s.max_slip_mm == 0.0 and s.time_in_slip == 0.0 and s.peak_torque_utilization < 1.0
    assert max(s.rms_error) < 0.5
    un = friction_plan("unoptimized")
    assert not un.analysis.check.fits and not check_nonlinear(un).passed
    s = simulate_plan(un).summary
    assert s.max_slip_mm > 10.0 and not s.passed
    violated = {f"vertex {v['vertex']}" for v in un.analysis.check.violations()}
    slipping = {leg["to"] for leg in s.legs if leg["slip_mm"] > 0.1}
    assert slipping and slipping <= violated | {"nominal", "max push"}
