"""The verdict's typed records (wrenchplan/verdict.py): they read and write exactly the stored
JSON of a real plan (keys, order, values), a verdict built from mappings equals one built
from records, and the one status vocabulary covers every status the map writes."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

import wrenchplan.api as wp
from wrenchplan.collision.report import ClearanceReport
from wrenchplan.io.solution_file import write_plan
from wrenchplan.map import dataset, figures, store
from wrenchplan.report.banner import clearance_text, verification_rows
from wrenchplan.verdict import (ACCEPTED, NOT_VERDICTS, POINT_STATUSES, STATUSES, Binding, ClearanceSummary,
                                DynamicSummary, NonlinearSummary, Verdict)
from wrenchplan.verification.run import dynamic_record

from conftest import TINY_TASK

PARTS = (("clearance", ClearanceSummary), ("nonlinear", NonlinearSummary), ("dynamic", DynamicSummary))


@pytest.fixture(scope="module")
def tiny_folder(tmp_path_factory):
    """The tiny plan written as ``solve`` writes it, and verified with the simulation."""
    folder = tmp_path_factory.mktemp("records") / "sol"
    folder.mkdir()
    write_plan(wp.solve_file(TINY_TASK), folder, ("ply",))
    wp.write_verification(wp.verify(folder, simulate=True), folder / "verify", figures=False)
    return folder


def stored_verdicts(folder: Path) -> list:
    sol = json.loads((folder / "solution.json").read_text())
    ver = json.loads((folder / "verify" / "verify.json").read_text())
    return [sol["verdict"], sol["unoptimized"]["verdict"], sol["check"]["verdict"], ver["verdict"]]


def same_json(a, b) -> bool:
    """Equal as written: the same keys in the same order, the same values."""
    return json.dumps(a) == json.dumps(b)


def test_stored_verdicts_round_trip(tiny_folder):
    verdicts = stored_verdicts(tiny_folder)
    assert verdicts[-1]["nonlinear"] is not None and verdicts[-1]["dynamic"] is not None  # every part is exercised
    for d in verdicts:
        v = Verdict.from_dict(d)
        assert same_json(v.to_dict(), d)  # status, reasons and notes recomputed to the same
        assert same_json(Binding.from_dict(d["binding"]).to_dict(), d["binding"])
        assert (v.binding.vertex, v.binding.constraint, v.binding.slack, v.binding.unit) == tuple(
            d["binding"][k] for k in ("vertex", "constraint", "slack", "unit"))
        for name, cls in PARTS:
            if d[name] is not None:
                rec = cls.from_dict(d[name])
                assert same_json(rec.to_dict(), d[name]) and getattr(v, name) == rec
                assert dict(rec) == d[name] and list(rec) == list(d[name])  # its mapping view is the stored one


def test_typed_fields_of_a_verification(tiny_folder):
    d = stored_verdicts(tiny_folder)[-1]
    nl, dyn = NonlinearSummary.from_dict(d["nonlinear"]), DynamicSummary.from_dict(d["dynamic"])
    assert nl.passed is d["nonlinear"]["passed"] and nl.min_slack == d["nonlinear"]["min_slack"]
    assert nl.min_slack_by_group == d["nonlinear"]["min_slack_by_group"] and nl.failures == tuple(d["nonlinear"]["failures"])
    assert "binding" in nl.extra and "binding" not in nl._typed()  # kept verbatim, not typed
    assert dyn.ran is True and dyn.rms_error == tuple(d["dynamic"]["rms_error"])
    assert dyn.rms_error_units == tuple(d["dynamic"]["rms_error_units"]) and isinstance(dyn.max_slip_mm, float)


def clearance_mapping(collide: bool) -> dict:
    """A clearance summary as :func:`~wrenchplan.collision.clearance.clearance_summary` writes it."""
    rep = ClearanceReport(True, "", -0.004 if collide else 0.013, ("l5", "r5"), "robot-robot",
                          (np.array([0.1, 0.2, 0.3]), np.array([0.1, 0.2, 0.31])),
                          {"robot-robot": (0.013, ("l5", "r5")), "support-tool": (0.001, ("l7", "support"))},
                          (("robot-robot", "l5", "r5", -0.004),) if collide else (), {"support-tool": 0.005})
    out = rep.to_dict()
    out.update(required=0.02, summary=rep.summary(), auto_pairs={"samples": 10, "disabled": []}, notes=["pairs set up"])
    return out


@pytest.mark.parametrize("collide", [False, True])
def test_clearance_record(collide):
    d = json.loads(json.dumps(clearance_mapping(collide)))  # as read back from solution.json
    rec = ClearanceSummary.from_dict(d)
    assert same_json(rec.to_dict(), d) and rec.points == ((0.1, 0.2, 0.3), (0.1, 0.2, 0.31))
    assert rec.required == 0.02 and rec.notes == ("pairs set up",) and set(rec.extra) == {"by_kind", "contact_depth",
                                                                                         "auto_pairs"}
    v = Verdict(True, 1.0, {}).with_clearance(rec)
    assert v.status == "infeasible" and v.notes == ("pairs set up",)
    assert v.state_problems[0].startswith("collision: l5 / r5" if collide else "clearance: l5 / r5 (robot-robot) 13.0 mm")
    assert clearance_text(rec).startswith("clearance: COLLISION l5 / r5" if collide else "clearance: min distance 13.0 mm")
    gone = ClearanceSummary.from_dict({k: v for k, v in d.items() if k != "notes"})
    assert "notes" not in gone and "notes" not in gone.to_dict() and gone.notes == ()  # absent stays absent


def test_verdict_from_mappings_equals_verdict_from_records():
    bind = {"vertex": 3, "constraint": "friction cone", "kind": "contact", "slack": 0.5, "unit": "N"}
    cl = json.loads(json.dumps(clearance_mapping(False)))
    nl = {"passed": True, "min_slack": 0.25, "unit": "N", "binding": {"point": "vertex 0"},
          "min_slack_by_group": {"contact [N]": 0.25}, "failures": []}
    dyn = dynamic_record(None, "no contact model")
    made = Verdict(True, 0.5, bind, {"contact": 0.5}, (), clearance=cl, nonlinear=nl, dynamic=dyn)
    typed = Verdict(True, 0.5, Binding(3, "friction cone", "contact", 0.5, "N"), {"contact": 0.5}, (),
                    ClearanceSummary.from_dict(cl), NonlinearSummary.from_dict(nl), DynamicSummary.from_dict(dyn))
    assert made == typed and same_json(made.to_dict(), typed.to_dict())
    assert isinstance(made.binding, Binding) and isinstance(made.dynamic, DynamicSummary)
    base = Verdict(True, 0.5, bind, {"contact": 0.5}, (), clearance=cl)
    assert base.with_verification(nl, dyn) == base.with_verification(NonlinearSummary.from_dict(nl),
                                                                    DynamicSummary.from_dict(dyn)) == made
    assert made.status == "fails-simulation" and made.reasons == ("simulation failed: simulation could not run: "
                                                                  "no contact model",)
    assert Verdict(True, 0.5, bind).with_clearance(cl) == Verdict(True, 0.5, bind).with_clearance(
        ClearanceSummary.from_dict(cl))


def test_absent_keys_and_old_files():
    dyn = dynamic_record(None, "unsupported")  # the short form: no max_error, no error_unit
    rec = DynamicSummary.from_dict(dyn)
    assert same_json(rec.to_dict(), dyn) and rec.max_error is None and "max_error" not in rec
    old = {"wrench_set_fits": True, "min_slack": 1.0, "binding": {"vertex": 0, "constraint": "c", "kind": "torque",
                                                                 "slack": 1.0, "unit": "N m"}}
    v = Verdict.from_dict(old)  # no min_slack_by_kind, state_problems nor parts: an older file
    assert v.status == "feasible" and v.clearance is None and v.to_dict()["binding"] == old["binding"]
    with pytest.raises(ValueError):
        Binding(0, "c", "torque", 1.0, "N m", key_order=("vertex", "nope"))
    with pytest.raises(ValueError):
        ClearanceSummary(True, extra={"ran": False})  # a typed key cannot also be kept verbatim


def test_banner_reads_the_records():
    """A simulation that could not run: one problem row saying why (the reason is the verdict's)."""
    v = Verdict(True, 1.0, {"vertex": 0, "constraint": "c", "kind": "torque", "slack": 1.0, "unit": "N m"}).with_verification(
        {"passed": True, "min_slack": 0.5, "unit": "N m", "min_slack_by_group": {"torque [N m]": 0.5},
         "linear_prediction_min_slack_by_group": {"torque [N m]": 0.75}, "failures": []},
        dynamic_record(None, "no contact model"))
    rows = verification_rows(v, {"nonlinear": {"max_tau_difference": 0.125, "tau_difference_unit": "N m"}},
                             {"torque": "N m"})
    assert rows == [["nonlinear statics (E) at every vertex", "passed"],
                    ["nonlinear min slack, least-effort tau' (per kind)", "torque 0.500 N m"],
                    ["linear-map prediction at the same points (per kind)", "torque 0.750 N m"],
                    ["max |tau_a nonlinear - linear|", "0.125 N m"],
                    ["closed-loop simulation", "FAILED"],
                    ["problem", "simulation could not run: no contact model"]]


# ------------------------------------------------------------------------------ statuses
def test_one_status_vocabulary():
    assert set(ACCEPTED) <= set(STATUSES) and not set(NOT_VERDICTS) & set(STATUSES)
    assert set(POINT_STATUSES) <= set(STATUSES) | set(NOT_VERDICTS)
    # map.nc's codes and legend are those of before the vocabulary moved (files stay readable)
    assert dataset.CODES == {"feasible": 0, "infeasible": 1, "unreachable": 2, "error": 3}
    assert dataset.LEGEND == "0: feasible, 1: infeasible, 2: unreachable, 3: error, -1: not computed"
    assert set(figures.MARKERS) - {"not computed"} <= set(POINT_STATUSES)
    for status in STATUSES:  # every verdict lands on a point status
        nl = {"passed": status != "fails-nonlinear"} if status in ("verified", "fails-nonlinear") else None
        dyn = {"passed": False} if status == "fails-simulation" else None
        v = Verdict(status != "infeasible", 1.0, {}, nonlinear=nl, dynamic=dyn)
        assert v.status == status and v.point_status in POINT_STATUSES
        assert v.point_status == ("feasible" if status in ACCEPTED else "infeasible")
    base = {"index": 0, "min_slack": 1.0}
    assert store.record_problem(dict(base, status="verified"), "0") is not None
    assert all(store.record_problem(dict(base, status=s), "0") is None for s in POINT_STATUSES)


def written_statuses(path: Path) -> set:
    """Every string constant a module writes as a point's ``status`` (``"status": X``,
    ``status=X``, ``rec["status"] = X``)."""
    tree, out = ast.parse(path.read_text(encoding="utf-8")), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            out |= {v.value for k, v in zip(node.keys, node.values)
                    if isinstance(k, ast.Constant) and k.value == "status" and isinstance(v, ast.Constant)}
        elif isinstance(node, ast.keyword) and node.arg == "status" and isinstance(node.value, ast.Constant):
            out.add(node.value.value)
    return out


def test_every_status_the_map_writes_is_in_the_vocabulary():
    root = Path(dataset.__file__).parent
    found = set().union(*(written_statuses(p) for p in root.glob("*.py")))
    assert found and found <= set(POINT_STATUSES), found - set(POINT_STATUSES)
