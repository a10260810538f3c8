"""The automatic collision set-up (issue 21, item 3) and the tool-frame check (item 4) on a
hand-made robot with known answers (stock robots: ``test_collision_setup_stock.py``).

The hand-made robot is built of spheres, whose capsules are the spheres themselves, so every
distance and fraction has a closed form:

* ``base`` (r 0.2 at the origin, and a post r 0.1 at (1, 0, 0)) and ``over`` (r 0.1, moved at
  most 0.05 in x and y by two prismatic joints): always overlapping, a designed overlap;
* ``over_tip`` on ``over`` across one revolute joint: adjacent to ``over``, overlapping ``base``;
* ``far`` (r 0.1 at y = 5, raised by two prismatic joints of 0.05 each) under a cap of ``base``
  (r 0.1 at (0, 5, 0.3)): never in collision, but within 20 mm when the two lifts sum to more
  than 0.08, in 8 % of the samples: checked; ``far`` is never near anything else;
* ``swing`` (r 0.1 at radius 1 on a turntable, angle uniform in [-pi, pi]): meets the post when
  ``2 sin(|theta|/2) <= 0.2``, i.e. in ``2 asin(0.1) / pi`` of the samples: checked.
"""

from __future__ import annotations

import json
import logging
from math import asin, pi
from types import SimpleNamespace

import pytest
import yaml
from click.testing import CliRunner

from wrenchplan.cli.robot import robot as robot_cmd
from wrenchplan.collision.clearance import clearance_summary, collision_model
from wrenchplan.collision.geometry import load_collision_geometry
from wrenchplan.collision.model import CollisionModel
from wrenchplan.collision.setup import ALWAYS, NEVER, classify_pairs
from wrenchplan.collision.spec_model import collision_setup
from wrenchplan.collision.tool_frames import check_tool_frames
from wrenchplan.environment import Environment
from wrenchplan.errors import InputError
from wrenchplan.io.environment_file import parse_disabled_pairs, read_srdf_disabled_pairs
from wrenchplan.io.plan_inputs import _spec_mapping
from wrenchplan.io.robot_file import read_robot_spec
from wrenchplan.io.srdf_file import srdf_text
from wrenchplan.model import RobotModel
from wrenchplan.spec.task_spec import Margins
from wrenchplan.verdict import Verdict


UR5 = "example-robot-data:ur_description/urdf/ur5_robot.urdf"
PANDA = "example-robot-data:panda_description/urdf/panda.urdf"


def _sphere(r, xyz=(0, 0, 0)):
    return f'<collision><origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}"/><geometry><sphere radius="{r}"/></geometry></collision>'


def _link(name, *collisions):
    return (f'<link name="{name}"><inertial><mass value="0.1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" '
            f'ixz="0" iyz="0"/></inertial>{"".join(collisions)}</link>')


def _joint(name, kind, parent, child, lo, hi, axis="0 0 1", xyz="0 0 0"):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/><axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" effort="10" velocity="1"/></joint>')


def spheres_urdf(over_xyz=(0, 0, 0)) -> str:
    parts = [_link("base", _sphere(0.2), _sphere(0.1, (1, 0, 0)), _sphere(0.1, (0, 5, 0.3))),
             _link("l1"), _joint("j1", "prismatic", "base", "l1", 0, 0.05, "1 0 0"),
             _link("over", _sphere(0.1, over_xyz)), _joint("j2", "prismatic", "l1", "over", 0, 0.05, "0 1 0"),
             _link("over_tip", _sphere(0.05, over_xyz)), _joint("j3", "revolute", "over", "over_tip", -1, 1),
             _link("m1"), _joint("k1", "prismatic", "base", "m1", 0, 0.05),
             _link("far", _sphere(0.1, (0, 5, 0))), _joint("k2", "prismatic", "m1", "far", 0, 0.05),
             _link("n1"), _joint("s1", "revolute", "base", "n1", -pi, pi),
             _link("swing", _sphere(0.1)), _joint("s2", "revolute", "n1", "swing", -1, 1, xyz="1 0 0")]
    return '<?xml version="1.0"?><robot name="spheres">' + "".join(parts) + "</robot>"


def write_spec(folder, urdf=None, **extra):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "spheres.urdf").write_text(urdf or spheres_urdf())
    spec = {"name": "spheres", "urdf": "spheres.urdf", "flexible_joints": [], "support_frame": "far",
            "task_frame": "far", **extra}
    (folder / "spheres.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    return folder / "spheres.yaml"


def load(path) -> RobotModel:
    return RobotModel(read_robot_spec(path))


def classes(setup) -> dict:
    return {frozenset((p.link1, p.link2)): p for p in setup.pairs}


def task_in(environment=None, clearance=0.02):
    return SimpleNamespace(environment=environment or Environment(), margins=Margins(clearance=clearance))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("WRENCHPLAN_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture(scope="module")
def spheres(tmp_path_factory):
    return load(write_spec(tmp_path_factory.mktemp("spheres")))


def test_classification_of_known_pairs(spheres):
    geoms, _ = load_collision_geometry(spheres)
    setup = classify_pairs(CollisionModel(spheres.model, geoms), geoms, spheres.neutral(), spheres.q_lower,
                           spheres.q_upper, samples=5000, seed=0, margin=0.02)
    c = classes(setup)
    assert len(c) == 10  # 5 links with geometry
    assert c[frozenset(("over", "over_tip"))].reason == "Adjacent"
    for pair in (("base", "over"), ("base", "over_tip")):
        p = c[frozenset(pair)]
        assert p.reason == ALWAYS and p.in_collision == 1.0 and p.at_neutral == pytest.approx(-0.3 if pair[1] == "over" else -0.25)
    nevers = {k for k, p in c.items() if p.reason == NEVER}
    assert nevers == {frozenset(p) for p in (("over", "far"), ("over_tip", "far"), ("far", "swing"),
                                             ("over", "swing"), ("over_tip", "swing"))}
    cap = c[frozenset(("base", "far"))]  # never touching, sometimes within the margin: checked
    assert cap.reason == "checked" and cap.in_collision == 0.0 and 0.0 < cap.min_distance < 0.005
    assert cap.within_margin == pytest.approx(0.08, abs=0.015) and cap.at_neutral == pytest.approx(0.1)
    # over/swing: |over| <= 0.0707 from the origin, swing at radius 1: >= 1 - 0.0707 - 0.2
    assert c[frozenset(("over", "swing"))].min_distance >= 1 - 0.0708 - 0.2
    s = c[frozenset(("base", "swing"))]
    assert s.reason == "checked" and s.at_neutral == pytest.approx(-0.2)  # in collision at neutral, yet rarely
    assert s.in_collision == pytest.approx(2 * asin(0.1) / pi, abs=0.015)  # 0.0638
    assert s.within_margin == pytest.approx(2 * asin(0.11) / pi, abs=0.015)  # 0.0702
    assert setup.disabled_pairs and set(map(frozenset, setup.disabled_pairs)) == nevers | {
        frozenset(("base", "over")), frozenset(("base", "over_tip"))}
    again = classify_pairs(CollisionModel(spheres.model, geoms), geoms, spheres.neutral(), spheres.q_lower,
                           spheres.q_upper, samples=5000, seed=0, margin=0.02)
    assert again == setup  # seeded: deterministic


def test_srdf_round_trip_through_the_reader(spheres, tmp_path):
    geoms, _ = load_collision_geometry(spheres)
    setup = collision_setup(spheres, geoms)
    path = tmp_path / "spheres.srdf"
    path.write_text(srdf_text(setup, "spheres", "spheres.yaml"))
    back = read_srdf_disabled_pairs(path)
    assert set(map(frozenset, back)) == {frozenset((p.link1, p.link2)) for p in setup.pairs if p.disabled}
    assert ("base", "swing") not in back and ("swing", "base") not in back
    reasons = {el.split('reason="')[1].split('"')[0] for el in path.read_text().splitlines() if "reason=" in el}
    assert reasons == {"Adjacent", "Always", "Never"}


def test_per_mount_srdf_mapped_through_its_prefix(tmp_path):
    folder = tmp_path / "mixed"
    write_spec(folder)
    (folder / "a.srdf").write_text('<robot name="x"><disable_collisions link1="base" link2="swing" reason="Never"/></robot>')
    segment = {"name": "torso", "joint": {"name": "b1", "type": "revolute", "axis": "x", "stiffness": 1000.0},
               "length": 0.1, "mass": 1.0, "com": [0, 0, 0.05], "inertia": [0.01, 0.01, 0.01, 0, 0, 0]}
    spec = {"name": "mixed", "base": {"segments": [segment], "mounts": [
        {"urdf": "spheres.urdf", "prefix": "a_", "parent": "torso", "srdf": "a.srdf"},
        {"urdf": "spheres.urdf", "prefix": "b_", "parent": "torso", "pose": {"xyz": [0, 20, 0]}}]},
        "support_frame": "a_far", "task_frame": "b_far"}
    (folder / "mixed.yaml").write_text(yaml.safe_dump(spec))
    s = read_robot_spec(folder / "mixed.yaml")
    assert s.disabled_pairs == (("a_base", "a_swing"),) and s.pairs_declared and not s.uses_auto_pairs
    # two stock arms, each with its own SRDF from example-robot-data
    spec["base"]["mounts"] = [{"urdf": UR5, "prefix": "ur_", "parent": "torso",
                               "srdf": "example-robot-data:ur_description/srdf/ur5.srdf"},
                              {"urdf": PANDA, "prefix": "pa_", "parent": "torso", "pose": {"xyz": [0, 1, 0]},
                               "srdf": "example-robot-data:panda_description/srdf/panda.srdf"}]
    spec.update(support_frame="ur_tool0", task_frame="pa_panda_hand")
    (folder / "mixed.yaml").write_text(yaml.safe_dump(spec))
    pairs = read_robot_spec(folder / "mixed.yaml").disabled_pairs
    assert ("ur_base_link", "ur_upper_arm_link") in pairs and ("pa_panda_hand", "pa_panda_link5") in pairs
    assert not any(a.startswith("pa_") and b.startswith("ur_") or a.startswith("ur_") and b.startswith("pa_")
                   for a, b in pairs) and not any(a == "base_link" for a, _ in pairs)
    spec["base"]["mounts"][0]["srdf"] = "missing.srdf"
    (folder / "mixed.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(InputError, match=r"base\.mounts\[0\]\.srdf"):
        read_robot_spec(folder / "mixed.yaml")


def test_cache_is_read_and_an_edited_urdf_recomputes(tmp_path, cache):
    path = write_spec(tmp_path / "r")
    first = collision_model(load(path), task_in())
    second = collision_model(load(path), task_in())  # a new model: only the disk cache is shared
    assert first.setup is not None and not first.setup.cached and second.setup.cached
    assert second.setup == first.setup and len(list((cache / "pairs").glob("*.json"))) == 1
    (tmp_path / "r" / "spheres.urdf").write_text(spheres_urdf(over_xyz=(0, 0, 3)))  # over moved away
    edited = collision_model(load(path), task_in())
    assert not edited.setup.cached and classes(edited.setup)[frozenset(("base", "over"))].reason == NEVER
    assert len(list((cache / "pairs").glob("*.json"))) == 2


def test_verdict_note_and_the_pairs_left_out(spheres, cache):
    q = spheres.neutral().copy()
    q[spheres.model.joints[spheres.model.getJointId("s1")].idx_q] = pi / 2  # swing away from the post
    summary = clearance_summary(spheres, task_in(), q)
    assert summary["collision_free"], summary["collisions"]  # base/over overlap, but is disabled
    notes = Verdict(True, 1.0, {}).with_clearance(summary).notes
    assert notes == ("collision pairs set up automatically (no SRDF declared): 2 designed overlaps, 5 never "
                     f"within 20 mm disabled; `wrenchplan robot {spheres.spec.source} --write-srdf FILE` writes them",)
    assert {tuple(d["pair"]) for d in summary["auto_pairs"]["disabled"]} >= {("base", "over")}
    assert _spec_mapping(spheres.spec, "x.urdf")["collision"] == {"disabled_pairs": []}  # a plan's copy: set up again
    assert Verdict(True, 1.0, {}).with_clearance(clearance_summary(spheres, task_in(), spheres.neutral())).status \
        == "infeasible"  # the post / swing pair is still checked


def test_opt_out_checks_every_pair(tmp_path, cache):
    model = load(write_spec(tmp_path / "r", collision={"auto_pairs": False}))
    assert not model.spec.uses_auto_pairs and _spec_mapping(model.spec, "x.urdf")["collision"]["auto_pairs"] is False
    cm = collision_model(model, task_in())
    assert cm.setup is None and ("base", "over") in {(p.name_a, p.name_b) for p in cm.pairs}
    summary = clearance_summary(model, task_in(), model.neutral())
    assert "notes" not in summary and ["base", "over"] in [c["pair"] for c in summary["collisions"]]
    assert not (cache / "pairs").exists()
    with pytest.raises(InputError, match="auto_pairs"):
        load(write_spec(tmp_path / "bad", collision={"auto_pairs": "no"}))


@pytest.mark.parametrize("xyz, rpy, reach", [((0, 5, 0.03), (0, 0, 0), 0.07),   # 30 mm above the centre: 70 mm inside
                                              ((0, 5, 0.11), (0, 0, 0), -0.01),  # 10 mm in front, within the clearance
                                              ((0, 5, 0.13), (0, 0, 0), None),   # clear
                                              ((0, 5, 0.11), (pi, 0, 0), 0.21)])  # z points back through the sphere
def test_tool_frame_warning_and_offset_by_hand(tmp_path, xyz, rpy, reach):
    frames = [{"name": "probe", "parent": "far", "xyz": list(xyz), "rpy": list(rpy)}]
    model = load(write_spec(tmp_path / "r", frames=frames, support_frame="probe"))
    geoms, _ = load_collision_geometry(model)
    warnings = check_tool_frames(model, geoms, CollisionModel(model.model, geoms).fits, 0.02)
    assert [w.role for w in warnings] == ([] if reach is None else ["support"])  # far: its own sphere is its tool
    if reach is None:
        return
    w = warnings[0]
    assert w.link == "far" and w.reach == pytest.approx(reach, abs=1e-12) and w.offset == pytest.approx(reach + 0.02)
    assert f">= {round(1e3 * (reach + 0.02))} mm further out along z (clearance 20 mm" in w.message()
    assert ("inside far's collision body" if reach > 0 else "in front of far's collision body") in w.message()


def test_cli_writes_and_refuses_to_replace(tmp_path, cache, caplog, monkeypatch):
    monkeypatch.setattr(logging.getLogger("wrenchplan"), "propagate", True)  # an earlier CLI test may have cut it
    spec = write_spec(tmp_path / "r", frames=[{"name": "probe", "parent": "far", "xyz": [0, 5, 0.03]}],
                      support_frame="probe")
    with caplog.at_level("WARNING", logger="wrenchplan"):
        collision_model(load(spec), task_in())  # as a solve builds it: the tool-frame warning is logged
    assert [r.getMessage() for r in caplog.records if "further out" in r.getMessage()] == [
        "spheres: support frame probe sits 70 mm inside far's collision body along its z: put the frame >= 90 mm "
        "further out along z (clearance 20 mm; a spec frame with parent: probe, xyz: [0, 0, 0.09])"]
    srdf, pairs = tmp_path / "out.srdf", tmp_path / "pairs.yaml"
    res = CliRunner().invoke(robot_cmd, [str(spec), "--out", str(tmp_path / "o1"), "--write-srdf", str(srdf),
                                         "--write-pairs", str(pairs)])
    assert res.exit_code == 0, res.output
    assert "designed overlaps (Always) 2, never within 20 mm (Never) 5, checked 2" in res.output
    assert "Always base / over: in collision in 100.0 % of the samples" in res.output
    assert "WARNING: support frame probe sits 70 mm inside far's collision body" in res.output
    record = json.loads((tmp_path / "o1" / "robot.json").read_text())
    assert record["collision"]["setup"]["counts"] == {"Adjacent": 1, "Always": 2, "Never": 5, "checked": 2}
    assert record["collision"]["in_use"] == "automatic" and len(record["tool_frames"]) == 1
    assert record["collision"]["tool_frames"][0]["offset"] == pytest.approx(0.09)
    listed = parse_disabled_pairs(yaml.safe_load(pairs.read_text())["collision"]["disabled_pairs"])
    assert set(map(frozenset, listed)) == set(map(frozenset, collision_model(load(spec), task_in()).setup.disabled_pairs))
    assert set(map(frozenset, read_srdf_disabled_pairs(srdf))) == set(map(frozenset, listed)) | {frozenset(("over", "over_tip"))}
    written = srdf.read_text()
    # an existing file: refused without --overwrite, and with it unless wrenchplan wrote it
    mine = tmp_path / "mine.srdf"
    mine.write_text("<robot name='mine'/>\n")
    for args, word in ((["--write-srdf", str(srdf)], "--overwrite"), (["--write-srdf", str(mine), "--overwrite"], "did not write")):
        res = CliRunner().invoke(robot_cmd, [str(spec), "--out", str(tmp_path / "o2")] + args)
        assert res.exit_code == 2 and word in res.output and "Traceback" not in res.output, res.output
    assert srdf.read_text() == written and mine.read_text() == "<robot name='mine'/>\n"
    assert not (tmp_path / "o2").exists()
    res = CliRunner().invoke(robot_cmd, [str(spec), "--out", str(tmp_path / "o3"), "--write-srdf", str(srdf), "--overwrite"])
    assert res.exit_code == 0 and srdf.read_text() == written  # its own file: replaced (same content)

