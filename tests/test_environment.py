"""Environment bodies and their task-file / robot-spec keys (issue 12)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wrenchplan.environment import (DEFAULT_BAR_RADIUS, DEFAULT_PANEL_THICKNESS, Box, Cylinder, Environment, HalfSpace,
                                    Panel, signed_distance_point)
from wrenchplan.errors import InputError
from wrenchplan.io.environment_file import (collision_disabled_pairs, parse_collision_keys, parse_disabled_pairs, parse_environment,
                                            read_srdf_disabled_pairs)
from wrenchplan.io.robot_file import example_robot_data_share
from wrenchplan.io.schema import Section
from wrenchplan.surfaces import BarSurface, PlaneSurface

FILE = Path("task.yaml")
WALL = PlaneSurface(np.array([-0.7, 0, 1.5]), np.array([-1.0, 0, 0]), np.array([0, 1.0, 0]), (-0.5, 0.5), (-0.4, 0.4))
BAR = BarSurface(np.array([-0.6, -0.3, 1.4]), np.array([-0.6, 0.3, 1.4]))
TASK = np.array([0.85, -0.05, 1.6])


def env(data, surface=WALL):
    data = {"support": {}, "task": {}, **data}
    return parse_environment(Section(data, FILE), surface, TASK)


def test_defaults_for_the_shipped_tasks():
    e = env({})
    assert isinstance(e.support, HalfSpace) and e.task is None and e.obstacles == ()
    assert signed_distance_point(e.support, [-0.6, 3.0, 0.0]) == pytest.approx(0.1)  # 10 cm in front of the wall
    assert signed_distance_point(e.support, [-0.8, 0.0, 1.5]) == pytest.approx(-0.1)  # behind it
    bar = env({}, BAR)
    assert isinstance(bar.support, Cylinder) and bar.support.radius == DEFAULT_BAR_RADIUS
    assert bar.support_contact_depth == DEFAULT_BAR_RADIUS  # the contact point is on the axis


def test_panel_support_and_task_surface():
    e = env({"support": {"thickness": 0.1}, "task": {"surface": {"normal": [1, 0, 0]}}})
    assert isinstance(e.support, Panel) and e.support.thickness == 0.1
    box = e.support.box()
    assert np.allclose(box.center, [-0.75, 0.0, 1.5]) and np.allclose(sorted(box.half_extents), [0.05, 0.4, 0.5])
    assert signed_distance_point(e.support, [-0.7, 0.7, 1.5]) == pytest.approx(0.2)  # beyond the u bound
    assert isinstance(e.task, HalfSpace) and np.allclose(e.task.point, TASK)
    e = env({"support": {"body": "panel"}, "task": {"surface": {"normal": [1, 0, 0], "u_axis": [0, 1, 0],
                                                                  "u_bounds": [-1, 1], "v_bounds": [-1, 1]}}})
    assert e.support.thickness == DEFAULT_PANEL_THICKNESS and isinstance(e.task, Panel)
    assert env({"support": {"body": "none"}}).support is None


def test_obstacle_list():
    e = env({"environment": [
        {"type": "box", "name": "crate", "center": [0, 1, 0.5], "half_extents": [0.1, 0.2, 0.3], "rpy": [0, 0, 1.5707963]},
        {"type": "half_space", "name": "floor", "point": [0, 0, 0], "normal": [0, 0, -1]},
        {"type": "capsule", "point": [0, 0, 0], "end": [0, 0, 1], "radius": 0.1},
        {"type": "panel", "point": [2, 0, 0], "normal": [1, 0, 0], "u_axis": [0, 1, 0], "u_bounds": [-1, 1], "v_bounds": [0, 2]},
    ]})
    crate, floor, caps, panel = e.obstacles
    assert isinstance(crate, Box) and signed_distance_point(crate, [0.0, 1.0, 0.5 + 0.4]) == pytest.approx(0.1)
    assert signed_distance_point(crate, [0.25, 1.0, 0.5]) == pytest.approx(0.05, abs=1e-6)  # rotated: x spans 0.2
    assert signed_distance_point(floor, [0, 0, 0.3]) == pytest.approx(0.3)
    assert caps.capped and caps.name == "obstacle_2" and signed_distance_point(caps, [0, 0, 1.3]) == pytest.approx(0.2)
    assert isinstance(panel, Panel)
    assert [b.name for b in e.bodies()] == ["support", "crate", "floor", "obstacle_2", "obstacle_3"]


@pytest.mark.parametrize("data, key, text", [
    ({"environment": [{"type": "box", "center": [0, 0, 0], "half_extents": [0.1, -0.2, 0.3]}]}, "environment[0].half_extents", "> 0"),
    ({"environment": [{"type": "cylinder", "point": [0, 0, 0], "end": [0, 0, 1], "radius": -0.1}]}, "environment[0].radius", "> 0"),
    ({"environment": [{"type": "cylinder", "point": [0, 0, 0], "end": [0, 0, 0], "radius": 0.1}]}, "environment[0].end", "zero length"),
    ({"environment": [{"type": "sphere"}]}, "environment[0].type", "not valid"),
    ({"environment": [{"type": "half_space", "point": [0, 0, 0], "normal": [0, 0, 1], "size": 1}]}, "environment[0].size", "unknown key"),
    ({"environment": [{"type": "half_space", "name": "support", "point": [0, 0, 0], "normal": [0, 0, 1]}]}, "environment[0].name", "reserved"),
    ({"environment": [{"type": "half_space", "name": "a", "point": [0, 0, 0], "normal": [0, 0, 1]}] * 2}, "environment", "unique"),
    ({"environment": {"type": "box"}}, "environment", "list"),
    ({"support": {"thickness": -0.05}}, "support.thickness", "> 0"),
    ({"support": {"body": "half_space", "thickness": 0.05}}, "support.thickness", "no thickness"),
    ({"support": {"radius": 0.05}}, "support.radius", "bar"),
    ({"support": {"body": "wall"}}, "support.body", "not valid"),
    ({"task": {"surface": {"normal": [0, 0, 0]}}}, "task.surface.normal", "non-zero"),
    ({"task": {"surface": {"normal": [1, 0, 0], "u_axis": [1, 0, 0], "u_bounds": [0, 1], "v_bounds": [0, 1]}}}, "task.surface.u_axis", "parallel"),
    ({"task": {"surface": {"normal": [1, 0, 0], "thickness": 0.1}}}, "task.surface.u_axis", "missing"),
])
def test_bad_input_names_file_and_key(data, key, text):
    with pytest.raises(InputError) as err:
        env(data)
    assert err.value.key == key and err.value.file == str(FILE) and text in str(err.value)


def test_bad_bar_input():
    with pytest.raises(InputError, match="support.radius"):
        env({"support": {"radius": 0}}, BAR)
    with pytest.raises(InputError, match="support.thickness"):
        env({"support": {"thickness": 0.1}}, BAR)


def test_disabled_pairs_and_srdf():
    assert parse_disabled_pairs([["a", "b"], ("c", "d")]) == (("a", "b"), ("c", "d"))
    with pytest.raises(InputError, match=r"disabled_pairs\[1\]"):
        parse_disabled_pairs([["a", "b"], ["c"]], FILE)
    srdf = example_robot_data_share() / "example-robot-data/robots/panda_description/srdf/panda.srdf"
    pairs = read_srdf_disabled_pairs(srdf, ("left_", "right_"))
    assert ("left_panda_link5", "left_panda_link7") in pairs and ("right_panda_hand", "right_panda_link7") in pairs
    assert all(a[:5] == b[:5] for a, b in pairs)  # no pair across the arms
    keys = parse_collision_keys(Section({"srdf": "example-robot-data/robots/panda_description/srdf/panda.srdf",
                                         "srdf_prefixes": ["left_", "right_"], "disabled_pairs": [["x", "y"]]}, FILE, "collision"),
                                Path("."), example_robot_data_share())
    assert keys.srdf == srdf and keys.srdf_prefixes == ("left_", "right_") and keys.disabled_pairs == (("x", "y"),)
    short = parse_collision_keys(Section({"srdf": "example-robot-data:panda_description/srdf/panda.srdf",
                                          "srdf_prefixes": ["left_", "right_"], "disabled_pairs": [["x", "y"]]}, FILE, "collision"),
                                 Path("."), example_robot_data_share())
    assert short.srdf == srdf and collision_disabled_pairs(short) == pairs + (("x", "y"),)
    assert collision_disabled_pairs(parse_collision_keys(Section({}, FILE, "collision"), Path("."))) == ()
    with pytest.raises(InputError, match="collision.srdf"):
        parse_collision_keys(Section({"srdf": "missing.srdf"}, FILE, "collision"), Path("."))


def test_dataclasses_validate():
    with pytest.raises(ValueError):
        Box([0, 0, 0], np.eye(3), [0.1, 0.0, 0.1])
    with pytest.raises(ValueError):
        Cylinder([0, 0, 0], [0, 0, 1], 0.0)
    with pytest.raises(ValueError):
        Environment(HalfSpace([0, 0, 0], [1, 0, 0], "a"), obstacles=(HalfSpace([0, 0, 0], [1, 0, 0], "a"),))
    assert signed_distance_point(Cylinder([0, 0, 0], [0, 0, 1], 0.1), [0.0, 0.0, 0.5]) == pytest.approx(-0.1)
    assert signed_distance_point(Cylinder([0, 0, 0], [0, 0, 1], 0.1), [0.2, 0.0, 1.2]) == pytest.approx(np.hypot(0.1, 0.2))
