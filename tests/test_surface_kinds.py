"""Surface kinds (wrenchplan/surfaces/): the registry drives the parser, a record round-trips,
and a new kind defined here (a sphere, registered in ``SURFACE_KINDS`` only) goes through
the task parser, the input checks, the IK targets, the configuration problem (3.33), its
equality polish and the report's scene without any other change."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import ClassVar, Tuple

import numpy as np
import pytest

from wrenchplan.errors import InputError
from wrenchplan.io.schema import load_mapping
from wrenchplan.io.task_file import read_task, task_from_mapping
from wrenchplan.solve.config_opt import polish_equalities
from wrenchplan.solve.config_problem import ConfigProblem, initial_contact_force
from wrenchplan.solve.task_sanity import check_task
from wrenchplan.surfaces import (SURFACE_KINDS, BarSurface, PlaneSurface, Surface, closest_point, surface_error,
                                 surface_from_record)

from conftest import ROOT, random_q
from test_config_problem import fd_jacobian

TASKS = ROOT / "tasks"
CENTRE = np.array([-0.8, 0.0, 1.5])  # the sphere touches bilateral_II's wall at its contact point
RADIUS = 0.1


@dataclass(frozen=True)
class SphereSurface(Surface):
    """``X_c = {x : |x - point| = radius}``: a ball the hand holds on to (a toy kind)."""

    radius: float = field()

    kind: ClassVar[str] = "sphere"
    keys: ClassVar[Tuple[str, ...]] = ("point", "sphere_radius")

    @classmethod
    def from_section(cls, sec):
        return cls(sec.array("point", (3,)), sec.number("sphere_radius", positive=True))

    def to_record(self):
        return {"kind": self.kind, "point": self.point.tolist(), "radius": self.radius}

    @classmethod
    def from_record(cls, record):
        return cls(np.asarray(record["point"], float), float(record["radius"]))

    def closest_point(self, p):
        d = p - self.point
        return self.point + self.radius * d / np.linalg.norm(d)

    def equalities(self, p):
        return np.array([np.linalg.norm(p - self.point) - self.radius])

    def equality_jacobian(self, p):
        d = p - self.point
        return (d / np.linalg.norm(d))[None, :]

    def inequalities(self, p):
        return np.array([])

    def support_body(self, s):
        if s.string("body", "none") != "none":
            raise s.error("body", "a sphere support has no collision body yet", ("none",))
        return None, 0.0

    def drawing(self, contact_point):
        return {"segment": np.vstack([self.point, contact_point]), "label": "support sphere X_c"}

    def describe(self):
        return f"sphere of radius {self.radius:g} m"


def _sphere_mapping(**support):
    data = copy.deepcopy(load_mapping(TASKS / "bilateral_II.yaml"))
    data["support"] = {"surface": "sphere", "point": CENTRE.tolist(), "sphere_radius": RADIUS,
                       "contact_point": [-0.7, 0.0, 1.5], **support}
    data["contact"]["normal"] = [-1.0, 0.0, 0.0]  # a sphere has no single normal
    return data


@pytest.fixture
def sphere_kind(monkeypatch):
    monkeypatch.setitem(SURFACE_KINDS, SphereSurface.kind, SphereSurface)
    return SphereSurface


def test_the_parser_takes_its_choices_and_keys_from_the_registry(sphere_kind):
    data = _sphere_mapping()
    data["support"]["surface"] = "disc"
    with pytest.raises(InputError) as err:
        task_from_mapping(data, TASKS / "bilateral_II.yaml")
    assert err.value.key == "support.surface" and err.value.choices == ["plane", "bar", "sphere"]
    assert err.value.reason == "'disc' is not valid" and err.value.file == str(TASKS / "bilateral_II.yaml")
    data = _sphere_mapping(normal=[1, 0, 0])  # a plane's key: not one of the sphere's
    with pytest.raises(InputError) as err:
        task_from_mapping(data, TASKS / "bilateral_II.yaml")
    assert err.value.key == "support.normal" and err.value.reason == "unknown key 'normal'"
    assert err.value.choices == ["surface", "point", "sphere_radius", "contact_point", "body", "thickness", "radius"]
    with pytest.raises(InputError, match="no collision body") as err:  # refused by its own class
        task_from_mapping(_sphere_mapping(body="cylinder"), TASKS / "bilateral_II.yaml")
    assert err.value.key == "support.body"


def test_a_new_kind_goes_through_the_configuration_problem(sphere_kind, dual_panda):
    task = task_from_mapping(_sphere_mapping(), TASKS / "bilateral_II.yaml")
    s = task.surface
    assert isinstance(s, SphereSurface) and task.environment.support is None
    p = np.array([0.3, -0.2, 1.9])
    np.testing.assert_allclose(np.linalg.norm(closest_point(s, p) - CENTRE), RADIUS, atol=1e-15)
    assert surface_error(s, p) == pytest.approx(np.linalg.norm(p - CENTRE) - RADIUS, abs=1e-15)
    check_task(task, dual_panda)  # no side plane to test; the contact point is on the sphere
    off = task_from_mapping(_sphere_mapping(contact_point=[-0.65, 0.0, 1.5]), TASKS / "bilateral_II.yaml")
    with pytest.raises(InputError, match="0.0500 m off the support surface") as err:
        check_task(off, dual_panda)
    assert err.value.key == "support.contact_point"

    prob = ConfigProblem(dual_panda, task)
    rows = len(dual_panda.flex_idx)
    assert prob.n_eq == 3 + 1 + rows  # position, the sphere's one row, the flexible rows of (E)
    rng = np.random.default_rng(4)
    q = random_q(dual_panda, rng, 0.6)
    z = prob.pack(q, rng.normal(0, 20, prob.n_c))
    J_fd = fd_jacobian(prob.equalities, z)
    scale = np.abs(J_fd).max(axis=1, keepdims=True) + 1e-9
    np.testing.assert_allclose(prob.equality_jacobian(z) / scale, J_fd / scale, atol=2e-6)
    ev = prob.evaluate(z)
    assert prob.equalities(z)[3] == pytest.approx(1e3 * (np.linalg.norm(ev.contact_point - CENTRE) - RADIUS), rel=1e-12)

    from wrenchplan.solve.seeding import initial_guess

    ik = initial_guess(dual_panda, task)  # the IK's support target is the sphere's closest point
    zp = polish_equalities(prob, prob.pack(ik.q, initial_contact_force(prob, ik.q)))
    assert np.abs(prob.equalities(zp)).max() < 1e-6
    assert surface_error(s, prob.evaluate(zp).contact_point) < 1e-9


def test_a_new_kind_is_drawn_by_the_report(sphere_kind):
    from wrenchplan.report.configuration_section import scene_surfaces

    task = task_from_mapping(_sphere_mapping(), TASKS / "bilateral_II.yaml")
    support = scene_surfaces(task, [-0.7, 0.0, 1.5])[0]
    assert support["label"] == "support sphere X_c"
    np.testing.assert_array_equal(support["segment"], [CENTRE, [-0.7, 0.0, 1.5]])


@pytest.mark.parametrize("name", ["bilateral_II", "friction_I", "extra/pipe_grasp_6d", "mast/friction_wall"])
def test_records_round_trip(name):
    s = read_task(TASKS / f"{name}.yaml").surface
    rec = s.to_record()
    assert rec["kind"] == type(s).kind and SURFACE_KINDS[rec["kind"]] is type(s)
    back = surface_from_record(rec)
    assert type(back) is type(s)
    for key, value in rec.items():
        if isinstance(value, list) and value and isinstance(value[0], float):
            np.testing.assert_allclose(back.to_record()[key], value, rtol=0, atol=1e-15)
        else:
            assert back.to_record()[key] == value
    p = np.array([0.1, 0.4, 1.2])
    assert surface_error(back, p) == pytest.approx(surface_error(s, p), abs=1e-14)
    with pytest.raises(ValueError, match="valid: plane, bar"):
        surface_from_record({**rec, "kind": "disc"})


def test_plane_and_bar_rows_of_the_configuration_problem():
    """Hand computations of the equality and bound rows [m] of each shipped kind."""
    wall = PlaneSurface(np.array([-0.7, 0.1, 1.5]), np.array([-2.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]),
                        (-0.5, 0.5), None)
    p = np.array([-0.9, 0.8, 1.2])
    np.testing.assert_allclose(wall.equalities(p), [0.2], atol=1e-15)  # 0.2 m beyond the wall along n = -x
    np.testing.assert_allclose(wall.inequalities(p), [-0.5 - 0.7, 0.7 - 0.5], atol=1e-15)  # u = 0.7 > 0.5
    np.testing.assert_array_equal(wall.equality_jacobian(p), [[-1.0, 0.0, 0.0]])
    assert wall.side_plane() is wall and "plane through" in wall.describe()
    bar = BarSurface(np.array([0.0, 0.0, 1.0]), np.array([0.0, 2.0, 1.0]))
    q = np.array([0.3, 2.5, 1.4])
    assert np.linalg.norm(bar.equalities(q)) == pytest.approx(0.5, abs=1e-15)  # 0.3, 0.4 off the axis
    np.testing.assert_allclose(bar.inequalities(q), [-2.5, 0.5], atol=1e-15)  # 0.5 m beyond the end
    J = bar.equality_jacobian(q)
    np.testing.assert_allclose(J @ np.array([0.0, 1.0, 0.0]), 0.0, atol=1e-15)  # blind along the axis
    np.testing.assert_allclose(J @ J.T, np.eye(2), atol=1e-15)
    assert bar.normal is None and bar.side_plane() is None and "length 2 m" in bar.describe()
    assert isinstance(wall, Surface) and isinstance(bar, Surface)
