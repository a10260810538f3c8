"""Contact kinds (wrenchplan/contacts): one module per kind plus a registry line.

A toy kind registered here (a bilateral box on the normal component only) runs through the
task parser, the vertex check and the polytopes without any other change; the shipped third
kind (frictionless unilateral) is checked against a hand computation.
"""

from __future__ import annotations


import numpy as np
import pytest
import yaml

from wrenchplan.solve.check import check_state
from wrenchplan.contacts import KINDS, UnilateralContact, register_contact_kind, tangent_basis
from wrenchplan.errors import InputError
from wrenchplan.io.task_file import read_task, task_from_mapping
from wrenchplan.state import State

from conftest import ROBOTS, TINY_STATE, TINY_TASK
from toy_contact import NormalBand


def tiny_task_doc(contact: dict) -> dict:
    doc = yaml.safe_load(TINY_TASK.read_text())
    doc["robot"] = str(ROBOTS / "tiny.yaml")
    doc["contact"] = contact
    return doc


def tiny_state() -> State:
    return State(TINY_STATE["q"], TINY_STATE["tau_a"], TINY_STATE["f_c"], np.diag(TINY_STATE["K_a"]))


def test_registered_toy_kind_runs_through_parser_check_and_polytopes(tiny, tmp_path):
    register_contact_kind(NormalBand)
    try:
        task = task_from_mapping(tiny_task_doc({"type": "normal_band", "lo": 5.0, "hi": 40.0}), tmp_path / "t.yaml")
        assert isinstance(task.contact, NormalBand)
        pc = check_state(tiny, task, tiny_state())
        # the support pushes f_c,x = -10 N at f_e* = 10 N along x; normal n = -x, so f_n = 10 N
        fn = pc.analysis.check.f_c @ task.contact.normal
        np.testing.assert_allclose(pc.analysis.check.slacks[:, -2], 40.0 - fn, atol=1e-9)
        np.testing.assert_allclose(pc.analysis.check.slacks[:, -1], fn - 5.0, atol=1e-9)
        assert pc.polytopes.contact is not None and pc.polytopes.contact.volume > 0
        # every point of W_e^c (vertices of the clipped set) maps to a contact force in the band
        resp = pc.analysis.response
        inside = pc.polytopes.contact.vertices
        fn_v = resp.f_c(inside) @ task.contact.normal
        assert np.all(fn_v >= 5.0 - 1e-6) and np.all(fn_v <= 40.0 + 1e-6)
    finally:
        KINDS.pop("normal_band")


def test_unknown_kind_lists_the_registered_ones(tmp_path):
    with pytest.raises(InputError) as err:
        task_from_mapping(tiny_task_doc({"type": "suction"}), tmp_path / "t.yaml")
    msg = str(err.value)
    assert "contact.type" in msg and all(k in msg for k in ("bilateral", "friction", "unilateral"))


def test_unilateral_slacks_by_hand():
    n = np.array([0.0, 0.0, 1.0])
    c = UnilateralContact(3, n, tangential_tol=2.0)
    t1, t2 = tangent_basis(n)
    assert abs(t1 @ n) < 1e-12 and abs(t2 @ n) < 1e-12 and np.cross(t1, t2) @ n == pytest.approx(1.0)
    F = np.array([[0.5, -1.0, 7.0], [3.0, 0.0, -1.0]])
    s = c.slacks(F, margin=1.0)
    for f, row in zip(F, s):
        expected = [f @ n - 1.0, 2.0 - f @ t1, 2.0 + f @ t1, 2.0 - f @ t2, 2.0 + f @ t2]
        np.testing.assert_allclose(row, expected, atol=1e-12)
    # a force along the normal with no tangential part is inside; pulling is not
    assert c.slacks(np.array([0.0, 0.0, 3.0]), 1.0).min() > 0 > c.slacks(np.array([0.0, 0.0, -3.0])).min()


def test_unilateral_task_on_the_tiny_robot(tiny, tmp_path):
    task = task_from_mapping(tiny_task_doc({"type": "unilateral", "tangential_tol": 0.5}), tmp_path / "t.yaml")
    pc = check_state(tiny, task, tiny_state())
    names = pc.analysis.check.names
    assert "f_c normal >= 0" in names
    assert pc.verdict.status in ("feasible", "infeasible")
    rec = task.contact.record()
    assert rec["type"] == "unilateral" and rec["tangential_tol"] == 0.5


def test_friction_task_file_reads_as_friction_model():
    task = read_task(ROBOTS.parent / "tasks" / "friction_II.yaml")
    assert task.contact.type == "friction" and task.contact.mesh_note().startswith("inscribed pyramid")
    assert task.contact.force_scale == 50.0
