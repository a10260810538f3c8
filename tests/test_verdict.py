"""The one verdict (wrenchplan/verdict.py): statuses, verification joined, round trip."""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.statics.feasibility import check_response
from wrenchplan.statics.response import TorqueBox, VertexResponse
from wrenchplan.spec.task_spec import Margins
from wrenchplan.verdict import STATUSES, Verdict, judge

BIND = {"vertex": 0, "constraint": "tau[j1] upper", "kind": "torque", "slack": 1.5, "unit": "N m"}


def make(fits=True, problems=(), **kw) -> Verdict:
    return Verdict(fits, 1.5 if fits else -0.5, dict(BIND, slack=1.5 if fits else -0.5), {"torque": 1.5},
                   tuple(problems), **kw)


@pytest.mark.parametrize("fits, problems, nonlinear, dynamic, status", [
    (True, (), None, None, "feasible"),
    (False, (), None, None, "infeasible"),
    (True, ("Kbar not positive definite",), None, None, "infeasible"),
    (True, (), {"passed": True}, None, "verified"),
    (True, (), {"passed": True}, {"passed": True}, "verified"),
    (True, (), {"passed": False}, {"passed": True}, "fails-nonlinear"),
    (True, (), {"passed": True}, {"passed": False}, "fails-simulation"),
    (False, (), {"passed": True}, {"passed": True}, "infeasible"),
])
def test_status(fits, problems, nonlinear, dynamic, status):
    v = make(fits, problems).with_verification(nonlinear, dynamic)
    assert v.status == status and status in STATUSES
    assert v.accepted == (status in ("feasible", "verified"))
    assert bool(v.reasons) == (not v.accepted)


def test_round_trip_and_reasons():
    v = make(False, ("tool position error 0.01 m > 0.0001",)).with_verification({"passed": False, "failures": ["x"]})
    d = v.to_dict()
    assert Verdict.from_dict(d) == v and Verdict.from_dict(d).to_dict() == d
    assert d["status"] == "infeasible" and d["reasons"][0].startswith("wrench set does not fit")


def test_clearance_joins_the_state_problems():
    ok = make().with_clearance({"ran": True, "min_distance": 0.05, "required": 0.02, "pair": ["a", "b"],
                                "kind": "robot-robot", "collisions": []})
    assert ok.status == "feasible" and ok.notes == ()
    close = make().with_clearance({"ran": True, "min_distance": 0.01, "required": 0.02, "pair": ["a", "b"],
                                   "kind": "robot-support", "collisions": []})
    assert close.status == "infeasible" and "clearance: a / b" in close.state_problems[0]
    hit = make().with_clearance({"ran": True, "min_distance": -0.1, "required": 0.02, "pair": ["l5", "r5"],
                                 "kind": "robot-robot",
                                 "collisions": [{"kind": "robot-robot", "pair": ["l5", "r5"], "distance": -0.1}]})
    assert hit.status == "infeasible" and "collision: l5 / r5" in hit.state_problems[0]
    unknown = make().with_clearance({"ran": False, "reason": "no collision geometry"})
    assert unknown.status == "feasible" and "clearance not checked" in unknown.notes[0]
    assert Verdict.from_dict(unknown.to_dict()).notes == unknown.notes


def test_judge_takes_the_vertex_check():
    """A hand-made 1-joint response: tau = 2 f, limits +/- 10, vertices 3 and 6 N."""
    box = TorqueBox(np.array([-10.0]), np.array([10.0]), ("j",), ("N m",))
    resp = VertexResponse(np.array([0.0]), np.array([0.0]), np.array([[2.0]]))
    V = np.array([[3.0], [6.0]])
    chk = check_response(V, resp, box, Margins())
    np.testing.assert_allclose(chk.slacks, [[4.0, 16.0], [-2.0, 22.0]])
    v = judge(chk, ())
    assert not v.wrench_set_fits and v.min_slack == pytest.approx(-2.0)
    assert v.binding["vertex"] == 1 and v.binding["constraint"] == "tau[j] upper"
    assert judge(check_response(V[:1], resp, box, Margins()), ()).status == "feasible"
