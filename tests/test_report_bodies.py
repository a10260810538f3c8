"""Every body the planner knew about is drawn and listed (issue 26, item 1): an ``environment:``
obstacle is a named node of ``scene.glb`` under the group ``bodies``, a patch of the
configuration figures, and a row of the report's "Bodies" table with its clearance; the
closest robot-body pair's witness points are drawn and lie on the two bodies.

The robot is the tiny test robot with collision (and visual) geometry: an axis-aligned box on
its torso and a ball on each tool (touching its surface at the tool frame; a ball is its own
capsule, so the optimiser's bodies are the meshes), so every distance has a closed form
(prismatic joints: no rotation), and a box obstacle ``crate`` 80 mm beside the task tool.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
import yaml
from click.testing import CliRunner

from wrenchplan.api import solve_file
from wrenchplan.cli.main import cli
from wrenchplan.environment import Box, signed_distance_point
from wrenchplan.io.solution_file import write_plan
from wrenchplan.report.glb_scene import GROUPS, Z_UP_TO_Y_UP

from conftest import ROBOTS, TINY_TASK
from test_report import md_tables

# link -> (centre in the link frame, full box size or ball radius) [m]
TORSO = ([0.0, 0.0, 0.2], [0.1, 0.1, 0.4])
BALLS = {"l_hand": ([0.02, 0.0, 0.0], 0.02), "r_tool": ([-0.02, 0.0, 0.0], 0.02)}
CRATE = {"type": "box", "name": "crate", "center": [0.2, 0.15, 0.5], "half_extents": [0.05, 0.05, 0.05]}


@pytest.fixture(scope="module")
def boxed_report(tmp_path_factory):
    """The tiny robot with collision boxes and the crate obstacle, solved and reported."""
    base = tmp_path_factory.mktemp("bodies")
    root = ET.parse(ROBOTS / "tiny.urdf").getroot()
    shapes = {"body": (TORSO[0], "box", {"size": " ".join(map(str, TORSO[1]))})}
    shapes.update({k: (c, "sphere", {"radius": str(r)}) for k, (c, r) in BALLS.items()})
    for link in root.iter("link"):
        if link.get("name") in shapes:
            centre, tag_name, attrs = shapes[link.get("name")]
            for tag in ("visual", "collision"):
                el = ET.SubElement(link, tag)
                ET.SubElement(el, "origin", xyz=" ".join(map(str, centre)), rpy="0 0 0")
                ET.SubElement(ET.SubElement(el, "geometry"), tag_name, **attrs)
    (base / "boxed.urdf").write_text(ET.tostring(root, encoding="unicode"))
    spec = yaml.safe_load((ROBOTS / "tiny.yaml").read_text())
    spec.update(name="tiny_boxed", urdf="boxed.urdf", collision={"auto_pairs": False})
    (base / "boxed.yaml").write_text(yaml.safe_dump(spec))
    task = yaml.safe_load(TINY_TASK.read_text())
    task.update(name="tiny_crate", robot=str(base / "boxed.yaml"), environment=[CRATE])
    (base / "task.yaml").write_text(yaml.safe_dump(task))
    folder = base / "sol"
    folder.mkdir()
    write_plan(solve_file(base / "task.yaml"), folder, ("ply",))
    result = CliRunner().invoke(cli, ["-q", "report", str(folder)])
    assert result.exit_code == 0, result.output
    rec = yaml.safe_load((folder / "solution.json").read_text())
    return folder, rec


def _link_shapes(rec) -> dict:
    """The collision bodies at q* as :mod:`wrenchplan.environment` solids (a ball: a capsule of
    zero length is not allowed, so ``(centre, radius)``); the tiny robot's joints are prismatic:
    a link frame's origin is the sum of the joint offsets and values."""
    q = dict(zip(rec["joint_names"], rec["q"]))
    body = np.array([q["flex_x"], 0, 0])
    origin = {"l_hand": body + [-0.2, 0, 0.5] + [q["l_x"], q["l_y"], q["l_z"]],
              "r_tool": body + [0.2, 0, 0.5] + [q["r_x"], q["r_y"], q["r_z"]]}
    out = {"body": Box(body + TORSO[0], np.eye(3), 0.5 * np.array(TORSO[1]))}
    out.update({k: (origin[k] + c, r) for k, (c, r) in BALLS.items()})
    return out


def _distance(shape, solid) -> float:
    """Exact distance [m] from a torso box or a ball to a box ``solid`` (separated bodies)."""
    if isinstance(shape, Box):  # box to box, both axis-aligned: the gaps along the axes
        gap = np.maximum(0.0, np.abs(shape.center - solid.center) - shape.half_extents - solid.half_extents)
        return float(np.linalg.norm(gap))
    centre, radius = shape
    return signed_distance_point(solid, centre) - radius


def _crate() -> Box:
    return Box(np.array(CRATE["center"]), np.eye(3), np.array(CRATE["half_extents"]))


def _crate_bounds():
    c, h = np.array(CRATE["center"]), np.array(CRATE["half_extents"])
    return c - h, c + h


def _world_nodes(scene) -> dict:
    """``{node name: world-frame (Z-up) vertices}`` of the loaded GLB's geometry nodes."""
    to_z_up = np.linalg.inv(Z_UP_TO_Y_UP)
    out = {}
    for geom, nodes in scene.graph.geometry_nodes.items():
        for node in nodes:
            T = to_z_up @ scene.graph[node][0]
            out[node] = trimesh.transform_points(scene.geometry[geom].vertices, T)
    return out


def test_scene_has_the_obstacle_under_bodies_at_its_pose(boxed_report):
    folder, _ = boxed_report
    scene = trimesh.load(folder / "scene.glb")
    parents = scene.graph.transforms.parents
    roots = {n for n, p in parents.items() if p == scene.graph.base_frame}
    assert roots <= set(GROUPS) and {"robot q*", "robot unoptimized", "polytopes", "bodies", "closest pair",
                                     "markers"} <= roots
    for nodes in scene.graph.geometry_nodes.values():  # every mesh node sits under one group
        assert all(parents[n] in GROUPS for n in nodes)
    assert parents["obstacle: crate"] == "bodies" and parents["support body"] == "bodies"
    # the group nodes carry the Z-up -> Y-up turn: in glTF the crate spans y = world z
    node = scene.graph.geometry_nodes["obstacle: crate"][0]
    gltf = trimesh.transform_points(scene.geometry["obstacle: crate"].vertices, scene.graph[node][0])
    lo, hi = _crate_bounds()
    assert np.allclose(gltf.min(axis=0), [lo[0], lo[2], -hi[1]], atol=1e-6)
    assert np.allclose(gltf.max(axis=0), [hi[0], hi[2], -lo[1]], atol=1e-6)
    world = _world_nodes(scene)
    assert np.allclose(world["obstacle: crate"].min(axis=0), lo, atol=1e-6)
    assert np.allclose(world["obstacle: crate"].max(axis=0), hi, atol=1e-6)
    # the robot at q* and the unoptimised robot are both there, the latter translucent
    assert parents["robot"] == "robot q*" and parents["robot unoptimized (meshes)"] == "robot unoptimized"
    assert scene.geometry["robot unoptimized (meshes)"].visual.material.baseColorFactor[3] < 255


def test_configuration_figure_has_a_patch_and_legend_entry_for_the_obstacle(boxed_report):
    from wrenchplan.io.plan_file import load_plan
    from wrenchplan.io.robot_geometry import load_robot_geometry
    from wrenchplan.report.build import analyse
    from wrenchplan.report.configuration_section import configuration_blocks

    folder, _ = boxed_report
    stored = load_plan(folder)
    figures = {}

    def keep(name, fig, caption, **kw):
        figures[name] = fig
        return name

    configuration_blocks(analyse(stored, folder), load_robot_geometry(stored.model), keep)
    lo, hi = _crate_bounds()
    for name in ("configuration", "configuration_optimized_vs_unoptimized"):
        fig = figures[name]
        for ax in fig.axes:
            patches = [c for c in ax.collections if c.get_gid() == "obstacle: crate"]
            assert len(patches) == 1, name
            faces = np.concatenate(patches[0]._faces)  # the 3D polygons matplotlib projects
            assert np.allclose(faces.min(axis=0), lo, atol=1e-9) and np.allclose(faces.max(axis=0), hi, atol=1e-9)
            # the closest robot-body pair is drawn: a dashed line between its witness points, 80 mm long
            lines = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
            seg = np.array([ln.get_data_3d() for ln in lines])[0].T
            assert abs(np.linalg.norm(seg[1] - seg[0]) - 0.08) < 2e-3
        legend = [t.get_text() for t in fig.legends[0].get_texts()]
        assert "obstacle: crate (box)" in legend and "closest robot-body pair (collision meshes)" in legend


def test_bodies_table_lists_the_obstacle_with_its_clearance(boxed_report):
    folder, rec = boxed_report
    md = (folder / "report.md").read_text()
    rows = md_tables(md)["bodies"]
    head = rows[0]
    table = {r[0]: dict(zip(head, r)) for r in rows[1:]}
    assert set(table) == {"support body", "obstacle: crate"}  # tiny_task.yaml has no task.surface
    crate = table["obstacle: crate"]
    assert crate["kind"] == "box" and "size 0.100 x 0.100 x 0.100 m" in crate["size and pose"]
    shapes = _link_shapes(rec)
    expected = {link: _distance(b, _crate()) for link, b in shapes.items()}
    link = min(expected, key=expected.get)
    assert crate["closest robot link"] == link == "r_tool"
    assert abs(float(crate["clearance at q* (mm)"]) - 1e3 * expected[link]) < 1.0
    assert float(crate["required clearance (mm)"]) == pytest.approx(1e3 * rec["margins"]["clearance"])
    # the same number as the collision check stored in solution.json for the obstacle kind
    assert float(crate["clearance at q* (mm)"]) == pytest.approx(
        1e3 * rec["verdict"]["clearance"]["by_kind"]["robot-obstacle"]["distance"], abs=0.051)
    # the support body (the wall x <= -0.2 m): its closest link that may not touch is the torso,
    # the support tool touches it and is listed apart
    wall = table["support body"]
    torso_gap = shapes["body"].center[0] - shapes["body"].half_extents[0] - (-0.2)
    assert wall["closest robot link"] == "body" and abs(float(wall["clearance at q* (mm)"]) - 1e3 * torso_gap) < 1.0
    assert wall["tool contact at q* (mm)"].startswith("l_hand: ")
    assert re.search(r"Closest robot-body pair at q\*: r_tool / obstacle: crate: \d+\.\d mm", md.replace("\\*", "*"))


def test_closest_pair_witness_points_lie_on_both_bodies(boxed_report):
    folder, rec = boxed_report
    scene = trimesh.load(folder / "scene.glb")
    parents = scene.graph.transforms.parents
    names = [n for n, p in parents.items() if p == "closest pair"]
    seg = next(n for n in names if n.startswith("closest pair: "))
    stated = float(re.search(r"\(([\d.]+) mm\)$", seg).group(1)) * 1e-3
    assert seg.startswith("closest pair: r_tool / obstacle: crate")
    world = _world_nodes(scene)
    p_robot = world["witness point on r_tool"].mean(axis=0)  # the sphere's centre
    p_body = world["witness point on obstacle: crate"].mean(axis=0)
    assert abs(np.linalg.norm(p_body - p_robot) - stated) < 1e-4
    assert abs(signed_distance_point(_crate(), p_body)) < 1e-5
    centre, radius = _link_shapes(rec)["r_tool"]
    assert abs(np.linalg.norm(p_robot - centre) - radius) < 1e-5
    # the segment node spans the two witness points
    ends = world[seg]
    assert np.linalg.norm(ends.max(axis=0) - ends.min(axis=0)) == pytest.approx(stated, abs=0.01)


def test_every_obstacle_kind_is_drawn_as_its_own_solid():
    """The drawn solids of a box (rotated), panel, cylinder, capsule and half-space: every vertex
    on the body's surface (the half-space: within the drawn slab behind its plane), and the
    solid spans the body (its extent along each axis)."""
    from wrenchplan.environment import Cylinder, HalfSpace, Panel
    from wrenchplan.report.body_solids import HALF_SPACE_DEPTH, solid

    c, s = np.cos(0.4), np.sin(0.4)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    bodies = [Box(np.array([0.3, -0.2, 0.9]), R, np.array([0.1, 0.05, 0.2]), "crate"),
              Panel(np.array([0.5, 0, 1.0]), np.array([0, 1.0, 0]), np.array([1.0, 0, 0]), (-0.2, 0.3), (0.0, 0.4),
                    0.03, "shelf"),
              Cylinder(np.array([0, 0, 0.2]), np.array([0.3, 0.4, 0.2]), 0.04, False, "pipe"),
              Cylinder(np.array([0, 0.1, 0.5]), np.array([0, 0.1, 0.9]), 0.03, True, "pole")]
    for body in bodies:
        drawn = solid(body, f"obstacle: {body.name}", (0.5, 0.5, 0.5, 0.5))
        sdf = np.array([signed_distance_point(body, v) for v in drawn.vertices])
        assert np.abs(sdf).max() < 1e-9, body.name
        assert len(drawn.faces) >= 12
    pipe = solid(bodies[2], "obstacle: pipe", (0.5, 0.5, 0.5, 0.5))
    along = (pipe.vertices - bodies[2].point) @ bodies[2].axis
    assert along.min() == pytest.approx(0.0, abs=1e-9) and along.max() == pytest.approx(bodies[2].length)
    pole = solid(bodies[3], "obstacle: pole", (0.5, 0.5, 0.5, 0.5))
    assert pole.vertices[:, 2].min() == pytest.approx(0.47) and pole.vertices[:, 2].max() == pytest.approx(0.93)
    wall = HalfSpace(np.array([1.0, 0, 0]), np.array([1.0, 0, 0]), "wall")
    drawn = solid(wall, "obstacle: wall", (0.5, 0.5, 0.5, 0.5), around=np.array([0.0, 0.3, 1.2]))
    sdf = np.array([signed_distance_point(wall, v) for v in drawn.vertices])
    assert sdf.max() < 1e-12 and sdf.min() == pytest.approx(-HALF_SPACE_DEPTH)
    assert drawn.vertices[:, 1:].mean(axis=0) == pytest.approx([0.3, 1.2])  # centred on the projected point
