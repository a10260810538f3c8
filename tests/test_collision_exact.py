"""The collision model's numbers against hand computations (issue 27): hand-built robots of
balls, capsules and a two-piece mesh on translation joints, where every signed distance is
``|c_a - c_b| - r_a - r_b`` (balls), ``-n . (c - p) - r`` (a ball and a wall) or a distance
to a segment, computed here with plain arithmetic; the vertices of the primitives written
out corner by corner; the rows ``min d - clearance`` / ``min d + depth`` and the repulsion
``f = gain sum (d0 - d)_+ J_d^T`` of :mod:`wrenchplan.collision.model`'s docstring by hand.
A model that read a capsule as its mesh, a wall that moved with a joint, a touching pair not
counted, or a pruned report that skipped a pair it had to compute fails these.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from wrenchplan.collision.model import HULL_TOL, CollisionModel, _fit, _hull, _vertices
from wrenchplan.collision.pairs import ROBOT_OBSTACLE, ROBOT_ROBOT, ROBOT_SUPPORT, ROBOT_TASK, SUPPORT_TOOL, TASK_TOOL
from wrenchplan.environment import Box, Environment, HalfSpace, signed_distance_point

CUBE = np.array([[sx, sy, sz] for sx in (-1.0, 1.0) for sy in (-1.0, 1.0) for sz in (-1.0, 1.0)])
CUBE_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                       [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
TET = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.05]])
TET_FACES = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])


# ---------------------------------------------------------------- hand-built robots
def _robot(n: int) -> pin.Model:
    """``2 n`` links (geometry goes on the first ``n``): link ``i`` on a 3-dof translation joint
    ``j<i>`` from the world, so its origin is ``q[3i:3i+3]``. Frame ids (link ``i``: ``2i + 2``)
    differ from joint ids (``i + 1``), and each is also a joint's id."""
    m = pin.Model()
    for i in range(2 * n):
        j = m.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), f"j{i}")
        m.appendBodyToJoint(j, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
        m.addBodyFrame(f"link{i}", j, pin.SE3.Identity(), m.addJointFrame(j, -1))
    return m


def _geom(m: pin.Model, i: int, shape, xyz=(0.0, 0.0, 0.0)) -> pin.GeometryObject:
    f = m.getFrameId(f"link{i}")
    return pin.GeometryObject(f"link{i}_0", m.frames[f].parentJoint, f, pin.SE3(np.eye(3), np.array(xyz, float)), shape)


def _mesh(V, T) -> coal.BVHModelOBBRSS:
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(len(T), len(V))
    bvh.addVertices(np.asarray(V, dtype=float))
    bvh.addTriangles(np.asarray(T))
    bvh.endModel()
    return bvh


def _q(*positions, n=3) -> np.ndarray:
    """The configuration of :func:`_robot` ``(n)`` with link ``i``'s origin at ``positions[i]``."""
    q = np.zeros(6 * n)
    for i, p in enumerate(positions):
        q[3 * i:3 * i + 3] = p
    return q


def _pair(cm, a, b):
    return next(k for k, p in enumerate(cm.pairs) if (p.name_a, p.name_b) == (a, b))


# the ball robot: three balls (link0: r 0.1, link1: r 0.1, link2: r 0.05, link2's ball 0.5 m
# along y from its origin) on 6 joints (so that every frame id is also a joint id), a support
# wall z <= -0.2 (link0 is the support tool), a task wall z >= 1 (link1 is the task tool) and a crate
RADII = (0.1, 0.1, 0.05)
OFFSETS = (np.zeros(3), np.zeros(3), np.array([0.0, 0.5, 0.0]))
SUPPORT = HalfSpace([0.0, 0.0, -0.2], [0.0, 0.0, -1.0], "support")
TASK = HalfSpace([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], "task")
CRATE = Box([1.0, 0.0, 0.0], np.eye(3), [0.1, 0.2, 0.3], "crate")
BAR_DEPTH = 0.01  # the environment's support_contact_depth (a bar's radius)


@pytest.fixture()  # per test: a construction result read by a test is its own check (mutmut)
def balls():
    m = _robot(3)
    geoms = [_geom(m, i, coal.Sphere(r), off) for i, (r, off) in enumerate(zip(RADII, OFFSETS))]
    env = Environment(SUPPORT, TASK, (CRATE,), support_contact_depth=BAR_DEPTH)
    return CollisionModel(m, geoms, env, support_frame=m.getFrameId("link0"), task_frame=m.getFrameId("link1"),
                          contact_depth=0.005)


def _hand_distances(cm, q):
    """Every pair's signed distance at ``q`` by hand: balls against balls and bodies."""
    centres = [q[3 * i:3 * i + 3] + OFFSETS[i] for i in range(3)]
    bodies = {"support": SUPPORT, "task": TASK, "crate": CRATE}
    out = []
    for p in cm.pairs:
        ia = int(p.name_a[-1])
        if p.name_b in bodies:
            out.append(signed_distance_point(bodies[p.name_b], centres[ia]) - RADII[ia])
        else:
            ib = int(p.name_b[-1])
            out.append(float(np.sqrt(np.sum((centres[ia] - centres[ib]) ** 2))) - RADII[ia] - RADII[ib])
    return np.array(out)


# ---------------------------------------------------------------- _vertices / _fit / _hull
def test_vertices_of_a_box_are_its_eight_corners():
    """A box of sides 0.2 x 0.4 x 0.6: the corners (+-0.1, +-0.2, +-0.3), x slowest, z fastest."""
    V = _vertices(coal.Box(0.2, 0.4, 0.6))
    hand = [[x, y, z] for x in (-0.1, 0.1) for y in (-0.2, 0.2) for z in (-0.3, 0.3)]
    np.testing.assert_allclose(V, hand, rtol=0, atol=1e-15)


def test_vertices_of_a_cylinder_are_a_circumscribed_16_gon_at_both_ends():
    """Cylinder r = 0.1, length 0.6: two rings of 16 points at z = -0.3 then z = +0.3, at the
    angles 2 pi k / 16, radius r / cos(pi / 16), so that every edge of the ring touches the
    circle (its midpoint at distance r) and the prism contains the cylinder."""
    V = _vertices(coal.Cylinder(0.1, 0.6))
    assert V.shape == (32, 3)
    R = 0.1 / np.cos(np.pi / 16)
    hand = []
    for z in (-0.3, 0.3):
        for k in range(16):
            hand.append([R * np.cos(2 * np.pi * k / 16), R * np.sin(2 * np.pi * k / 16), z])
    np.testing.assert_allclose(V, hand, rtol=0, atol=1e-15)
    ring = V[:16, :2]
    mids = 0.5 * (ring + np.roll(ring, -1, axis=0))
    np.testing.assert_allclose(np.linalg.norm(mids, axis=1), 0.1, rtol=0, atol=1e-15)


def test_vertices_of_a_mesh_and_of_a_convex_are_their_points():
    """A mesh's vertices as given (every one, interior points too); a convex's points (the
    hull of the cube's corners and its centre: the 8 corners); any geometry exposing
    ``vertices()`` (another bounding-volume type) or ``points()`` is read through them; balls,
    capsules and ellipsoids have no vertices (``None``)."""
    V = np.vstack([0.1 * CUBE, [[0.0, 0.0, 0.0]]])
    got = _vertices(_mesh(V, CUBE_FACES))
    assert got.dtype == float
    np.testing.assert_array_equal(got, V)
    pts = coal.StdVec_Vec3s()
    for v in V:
        pts.append(v)
    convex = coal.Convex.convexHull(pts, False, "Qt")
    got = _vertices(convex)
    assert got.shape == (8, 3) and got.dtype == float
    assert {tuple(v) for v in got} == {tuple(v) for v in 0.1 * CUBE}

    class OtherBVH:
        def vertices(self):
            return V[:4].copy()

    class OtherConvex:
        def points(self):
            return V[:3].copy()

    np.testing.assert_array_equal(_vertices(OtherBVH()), V[:4])
    np.testing.assert_array_equal(_vertices(OtherConvex()), V[:3])
    for shape in (coal.Sphere(0.1), coal.Capsule(0.1, 0.4), coal.Ellipsoid(0.1, 0.2, 0.3)):
        assert _vertices(shape) is None


def test_balls_and_capsules_are_fitted_exactly():
    """A ball of radius 0.1: the segment is its centre (0, 0, 0) twice; a capsule r 0.05,
    length 0.4: the segment (0, 0, -0.2) -> (0, 0, 0.2) along its z axis, radius 0.05 (no
    padding: these are the shapes themselves)."""
    fit = _fit(coal.Sphere(0.1))
    for end in (fit.a, fit.b):
        assert end.shape == (3,)
        np.testing.assert_array_equal(end, [0.0, 0.0, 0.0])
    assert type(fit.radius) is float and fit.radius == 0.1
    fit = _fit(coal.Capsule(0.05, 0.4))
    assert fit.a.shape == fit.b.shape == (3,)
    np.testing.assert_array_equal(fit.a, [0.0, 0.0, -0.2])
    np.testing.assert_array_equal(fit.b, [0.0, 0.0, 0.2])
    assert type(fit.radius) is float and fit.radius == 0.05
    assert fit.length == pytest.approx(0.4, abs=1e-15)


def test_a_geometry_without_vertices_cannot_be_fitted():
    """An ellipsoid (no vertices) and an empty point set: a TypeError naming the type."""
    with pytest.raises(TypeError, match="^cannot fit a capsule to Ellipsoid$"):
        _fit(coal.Ellipsoid(0.1, 0.2, 0.3))

    class EmptyMesh:
        def vertices(self):
            return np.zeros((0, 3))

    with pytest.raises(TypeError, match="^cannot fit a capsule to EmptyMesh$"):
        _fit(EmptyMesh())


def test_the_hull_of_a_mesh_is_its_convex_hull_and_a_primitive_is_itself():
    """The cube's corners and centre: a convex of the 8 corners whose distances are the box's
    (a ball 0.5 m above the centre, r 0.1: 0.5 - 0.1 - 0.1 = 0.3); a primitive is returned as is."""
    V = np.vstack([0.1 * CUBE, [[0.0, 0.0, 0.0]]])
    h = _hull(_mesh(V, CUBE_FACES))
    assert isinstance(h, coal.ConvexBase) and h.num_points == 8
    assert {tuple(v) for v in np.array(h.points())} == {tuple(v) for v in 0.1 * CUBE}
    d = coal.distance(h, coal.Transform3s(np.eye(3), np.zeros(3)), coal.Sphere(0.1),
                      coal.Transform3s(np.eye(3), np.array([0.0, 0.0, 0.5])), coal.DistanceRequest(), coal.DistanceResult())
    assert d == pytest.approx(0.3, abs=1e-9)
    ball = coal.Sphere(0.1)
    assert _hull(ball) is ball


# ---------------------------------------------------------------- distances of the ball robot
Q_BALLS = _q([0.03, -0.02, 0.05], [0.21, 0.0, 0.1], [0.4, 0.1, 0.2], [1.0, 2.0, 3.0], [-1.0, 0.5, 0.7], [0.3, -0.3, 0.9])


def test_the_shapes_of_the_ball_robot(balls):
    """Before any distance: a ball's fitted capsule has zero length, so its capsule shape is
    the ball itself (``coal.Sphere`` of the same radius, at the link's placement); the mesh
    and hull shapes are the ball; the walls are ``coal.Halfspace(n, d)`` (solid ``n.x <= d``:
    z <= -0.2 and -z <= -1) and the crate a ``coal.Box`` of half sides (0.1, 0.2, 0.3)."""
    for i, r in enumerate(RADII):
        for gm in (balls.capsule_geometry, balls.mesh_geometry):
            obj = gm.geometryObjects[i]
            assert isinstance(obj.geometry, coal.Sphere) and obj.geometry.radius == r
            np.testing.assert_array_equal(obj.placement.translation, OFFSETS[i])
        assert isinstance(balls._hulls[i], coal.Sphere) and balls._hulls[i].radius == r
    for gm in (balls.capsule_geometry, balls.mesh_geometry):
        support, task, crate = (gm.geometryObjects[k].geometry for k in (3, 4, 5))
        assert isinstance(support, coal.Halfspace) and isinstance(task, coal.Halfspace)
        np.testing.assert_array_equal(support.n, [0.0, 0.0, 1.0])
        np.testing.assert_array_equal(task.n, [0.0, 0.0, -1.0])
        assert (support.d, task.d) == (pytest.approx(-0.2, abs=1e-15), pytest.approx(-1.0, abs=1e-15))
        assert isinstance(crate, coal.Box)
        np.testing.assert_allclose(crate.halfSide, [0.1, 0.2, 0.3], rtol=0, atol=1e-15)


def test_ball_distances_are_centre_distance_minus_radii(balls):
    """Capsule, hull and mesh distances of balls are all the exact ``|c_a - c_b| - r_a - r_b``
    (negative: the overlap) and ``d(centre) - r`` to the walls and the crate. The balls are
    placed by the joints of their links (joint id != frame id), the bodies stay put whatever
    the joints do."""
    hand = _hand_distances(balls, Q_BALLS)
    assert hand[_pair(balls, "link0", "link1")] < 0  # the balls 0 and 1 overlap
    for d in (balls.capsule_distances(Q_BALLS), balls.hull_distances(Q_BALLS), balls.mesh_distances(Q_BALLS)):
        np.testing.assert_allclose(d, hand, rtol=0, atol=1e-9)
    kinds = {p.kind for p in balls.pairs}
    assert kinds == {ROBOT_ROBOT, ROBOT_SUPPORT, ROBOT_TASK, ROBOT_OBSTACLE, SUPPORT_TOOL, TASK_TOOL}


def test_clearance_rows_are_the_minimum_minus_the_clearance_or_plus_the_depth(balls):
    """Per kind ``min d - clearance`` (may not touch) and ``min d + depth`` (tool contacts,
    support depth = 0.005 + the bar depth 0.01, task depth 0.005), by hand."""
    hand = _hand_distances(balls, Q_BALLS)
    kinds = np.array([p.kind for p in balls.pairs])
    rows = balls.clearance_rows(Q_BALLS, 0.02)
    assert balls.row_kinds == (ROBOT_ROBOT, ROBOT_SUPPORT, ROBOT_TASK, ROBOT_OBSTACLE, SUPPORT_TOOL, TASK_TOOL)
    offset = {SUPPORT_TOOL: 0.005 + BAR_DEPTH, TASK_TOOL: 0.005}
    expected = [hand[kinds == k].min() + offset[k] if k in offset else hand[kinds == k].min() - 0.02 for k in balls.row_kinds]
    np.testing.assert_allclose(rows, expected, rtol=0, atol=1e-9)


def test_mesh_report_of_the_balls_by_hand(balls):
    """The closest free pair, its witness points ``c_a + r_a u`` and ``c_b - r_b u`` (u the unit
    vector a -> b), every kind's minimum and the collisions, all by hand."""
    q = _q([0.0, 0.0, 0.5], [0.3, 0.4, 0.5], [-0.5, 0.0, 0.5])  # apart: ball 0 - ball 1 gap 0.5 - 0.2
    hand = _hand_distances(balls, q)
    rep = balls.mesh_report(q)
    assert rep.ran is True and rep.reason == ""
    assert rep.pair == ("link0", "link1") and rep.kind == ROBOT_ROBOT
    assert rep.min_distance == pytest.approx(0.3, abs=1e-12)
    u = np.array([0.6, 0.8, 0.0])
    np.testing.assert_allclose(rep.points[0], np.array([0.0, 0.0, 0.5]) + 0.1 * u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rep.points[1], np.array([0.3, 0.4, 0.5]) - 0.1 * u, rtol=0, atol=1e-12)
    kinds = [p.kind for p in balls.pairs]
    for kind in set(kinds):
        idx = [k for k, kk in enumerate(kinds) if kk == kind]
        k = idx[int(np.argmin(hand[idx]))]
        assert rep.by_kind[kind][1] == (balls.pairs[k].name_a, balls.pairs[k].name_b)
        assert rep.by_kind[kind][0] == pytest.approx(hand[k], abs=1e-9)
    assert rep.collisions == ()
    assert rep.contact_depth == {SUPPORT_TOOL: pytest.approx(0.015, abs=1e-15), TASK_TOOL: 0.005}
    # overlapping balls 0/1 (by 0.01) and ball 2 in the crate (by 0.02): sorted, deepest first
    q = _q([0.0, 0.0, 0.0], [0.19, 0.0, 0.0], [0.87, -0.5, 0.0])
    rep = balls.mesh_report(q)
    assert [c[:3] for c in rep.collisions] == [(ROBOT_OBSTACLE, "link2", "crate"), (ROBOT_ROBOT, "link0", "link1")]
    np.testing.assert_allclose([c[3] for c in rep.collisions], [-0.02, -0.01], rtol=0, atol=1e-9)
    assert rep.min_distance == pytest.approx(-0.02, abs=1e-9) and rep.pair == ("link2", "crate")


def test_tool_contacts_within_and_beyond_their_depth(balls):
    """Ball 0 (the support tool) 12 mm into the support wall: within its depth 0.005 + 0.01
    (not a collision, row +3 mm); 20 mm in: a support-tool collision of -20 mm."""
    rest = ([0.3, -0.3, 0.4], [-0.4, 0.2, 0.5])
    q = _q([0.0, 0.0, -0.112], *rest)
    assert balls.depth == {SUPPORT_TOOL: pytest.approx(0.015, abs=1e-15), TASK_TOOL: 0.005}
    rep = balls.mesh_report(q)
    assert rep.by_kind[SUPPORT_TOOL] == (pytest.approx(-0.012, abs=1e-9), ("link0", "support"))
    assert rep.collisions == ()
    row = balls.clearance_rows(q, 0.02)[balls.row_kinds.index(SUPPORT_TOOL)]
    assert row == pytest.approx(0.003, abs=1e-9)
    rep = balls.mesh_report(_q([0.0, 0.0, -0.12], *rest))
    assert [c[:3] for c in rep.collisions] == [(SUPPORT_TOOL, "link0", "support")]
    assert rep.collisions[0][3] == pytest.approx(-0.02, abs=1e-9)


def test_repulsion_of_a_tool_contact_starts_beyond_its_depth(balls):
    """``f = gain (d0 - d)_+ dd/dq`` with ``d0 = -depth`` for the support tool: ball 0 12 mm in
    (depth 15 mm): no force; 20 mm in: ``gain * 0.005`` up along z on joint 0 (dd/dz = 1), and
    its Gauss-Newton stiffness ``gain`` on that axis; nothing on the other joints (all far)."""
    rest = ([0.3, -0.3, 0.4], [-0.4, 0.2, 0.5])
    gain = 100.0
    f, K = balls.repulsion_terms(_q([0.0, 0.0, -0.112], *rest), 0.02, gain)
    np.testing.assert_array_equal(f, np.zeros(18))
    np.testing.assert_array_equal(K, np.zeros((18, 18)))
    f, K = balls.repulsion_terms(_q([0.0, 0.0, -0.12], *rest), 0.02, gain)
    hand = np.zeros(18)
    hand[2] = gain * 0.005
    np.testing.assert_allclose(f, hand, rtol=0, atol=1e-9)
    hand_K = np.zeros((18, 18))
    hand_K[2, 2] = gain
    np.testing.assert_allclose(K, hand_K, rtol=0, atol=1e-9)
    # a free pair: balls 0 and 2 at 10 mm with clearance 20 mm push apart along y
    f = balls.repulsion(_q([0.0, 0.0, 0.2], [0.3, -0.3, 0.4], [0.0, -0.5 + 0.16, 0.2]), 0.02, gain)
    hand = np.zeros(18)
    hand[1], hand[7] = -gain * 0.01, gain * 0.01
    np.testing.assert_allclose(f, hand, rtol=0, atol=1e-9)


def test_geometry_objects_hang_on_their_links_and_the_bodies_on_the_world(balls):
    """The capsule and mesh geometry objects keep the links' joint and frame; the environment's
    are ``env:<name>`` on the world (joint 0, frame 0), in the environment's order."""
    for gm in (balls.capsule_geometry, balls.mesh_geometry):
        objs = gm.geometryObjects
        for i in range(3):
            f = balls.model.getFrameId(f"link{i}")
            assert (objs[i].parentJoint, objs[i].parentFrame) == (balls.model.frames[f].parentJoint, f)
        assert [(o.name, o.parentJoint, o.parentFrame) for o in list(objs)[3:]] == \
            [("env:support", 0, 0), ("env:task", 0, 0), ("env:crate", 0, 0)]


def test_a_model_built_directly_starts_with_nothing_disabled(balls):
    """Attributes of a model built by the constructor: it ran, no reason, no pair disabled
    automatically, no automatic set-up."""
    assert balls.ran is True and balls.reason == ""
    assert balls.auto_disabled == () and balls.setup is None


# ---------------------------------------------------------------- touching
def test_a_gap_up_to_one_nanometre_is_touching():
    """Two points (balls of radius 0): a gap <= 1e-9 m is touching, distance 0 and a colliding
    link pair ("touch or overlap"); 2e-9 m stays a gap."""
    m = _robot(2)
    cm = CollisionModel(m, [_geom(m, 0, coal.Sphere(0.0)), _geom(m, 1, coal.Sphere(0.0))])
    for gap in (1e-9, 5e-10):
        q = _q([0.0, 0.0, 0.0], [gap, 0.0, 0.0], n=2)
        assert cm.hull_distances(q)[0] == gap  # the raw distance, before the rule
        assert cm.mesh_distances(q)[0] == 0.0
        assert cm.colliding_links(q) == (("link0", "link1"),)
    q = _q([0.0, 0.0, 0.0], [2e-9, 0.0, 0.0], n=2)
    assert cm.mesh_distances(q)[0] == pytest.approx(2e-9, rel=1e-6)
    assert cm.colliding_links(q) == ()


# ---------------------------------------------------------------- degenerate models
def test_a_model_without_geometry_or_with_a_reason_does_not_run():
    """No geometry: the reason says so, every report is "not checked" (``ran`` False in the
    JSON), nothing collides; geometry with a reason (a mesh not loaded) does not run either;
    a motion of no states gives state 0 and a report that did not run, with the reason."""
    m = _robot(2)
    q = np.zeros(m.nq)
    bare = CollisionModel(m, [])
    assert bare.ran is False and bare.reason == "the robot has no collision geometry"
    rep = bare.mesh_report(q)
    assert rep.ran is False and rep.reason == "the robot has no collision geometry"
    assert rep.to_dict()["ran"] is False
    assert bare.colliding_links(q) == ()
    i, rep = bare.worst_along([])
    assert i == 0 and rep.ran is False and rep.reason == "the robot has no collision geometry"
    i, rep = bare.worst_along([q, q])
    assert i == 0 and rep.ran is False and rep.reason == "the robot has no collision geometry"
    geoms = [_geom(m, 0, coal.Sphere(0.1)), _geom(m, 1, coal.Sphere(0.1))]
    failed = CollisionModel(m, geoms, reason="mesh missing")
    assert failed.ran is False and failed.reason == "mesh missing" and not failed.pairs
    assert failed.mesh_report(q).reason == "mesh missing"
    ok = CollisionModel(m, geoms)
    i, rep = ok.worst_along([])
    assert i == 0 and rep.ran is False and rep.reason == ""


def test_a_model_without_pairs_has_empty_distance_vectors():
    """One link, no environment: no pair; every distance vector has length 0, no rows."""
    m = _robot(1)
    cm = CollisionModel(m, [_geom(m, 0, coal.Sphere(0.1))])
    q = np.zeros(m.nq)
    assert cm.ran and cm.pairs == ()
    for d in (cm.capsule_distances(q), cm.hull_distances(q), cm.mesh_distances(q), cm.clearance_rows(q, 0.02)):
        assert d.shape == (0,)
    assert cm.colliding_links(q) == ()
    # a motion of such a model was checked: nothing may touch, so nothing is near (it said
    # "clearance not checked" before)
    i, rep = cm.worst_along([q, q])
    assert i == 0 and rep.ran is True and rep.reason == "" and rep.collision_free and rep.min_distance == np.inf
    assert cm.mesh_report(q).reason == "" and cm.mesh_report(q).summary() == "clear: no two bodies that may not touch can meet"


def test_one_or_two_vertices_get_a_capsule_around_them():
    """A degenerate mesh of one or two points: the capsule holds the points (it raised an
    IndexError from the SVD, not the "cannot fit" message)."""
    from wrenchplan.collision.capsule_fit import PADDING, fit_capsule

    for V in (np.array([[0.1, -0.2, 0.3]]), np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.2]])):
        fit = fit_capsule(V)
        ab = fit.b - fit.a
        for p in V:
            t = np.clip((p - fit.a) @ ab / max(ab @ ab, 1e-300), 0.0, 1.0)
            assert np.linalg.norm(p - (fit.a + t * ab)) <= fit.radius + 1e-9
        assert fit.radius >= PADDING - 1e-12


def test_a_model_of_tool_contacts_only_reports_them():
    """Only the support tool against the support wall (no pair that may not touch): the report
    ran, has no minimum free distance, lists the contact, its depth, and its collision when
    deeper than allowed (``d < -depth``; exactly at the depth is allowed)."""
    m = _robot(1)
    env = Environment(SUPPORT)
    cm = CollisionModel(m, [_geom(m, 0, coal.Sphere(0.1))], env, support_frame=m.getFrameId("link0"), contact_depth=0.005)
    assert [p.kind for p in cm.pairs] == [SUPPORT_TOOL]
    rep = cm.mesh_report(_q([0.0, 0.0, -0.103], n=1))
    assert rep.ran is True and rep.reason == "" and rep.collision_free
    assert rep.min_distance == np.inf and rep.kind == ""
    assert rep.by_kind == {SUPPORT_TOOL: (pytest.approx(-0.003, abs=1e-9), ("link0", "support"))}
    assert rep.contact_depth == {SUPPORT_TOOL: 0.005}
    assert rep.to_dict()["ran"] is True
    # exactly at the allowed depth (numbers exact in binary: depth 2^-7, wall z <= -0.25, ball
    # r 0.125): not deeper than allowed, so no collision
    wall = Environment(HalfSpace([0.0, 0.0, -0.25], [0.0, 0.0, -1.0], "support"))
    deep = CollisionModel(m, [_geom(m, 0, coal.Sphere(0.125))], wall, support_frame=m.getFrameId("link0"),
                          contact_depth=2.0 ** -7)
    at = deep.mesh_report(_q([0.0, 0.0, -0.25 + 0.125 - 2.0 ** -7], n=1))
    assert at.by_kind[SUPPORT_TOOL][0] == -(2.0 ** -7) and at.collisions == ()
    rep = cm.mesh_report(_q([0.0, 0.0, -0.11], n=1))
    assert not rep.collision_free
    assert [c[:3] for c in rep.collisions] == [(SUPPORT_TOOL, "link0", "support")]
    assert rep.collisions[0][3] == pytest.approx(-0.01, abs=1e-9)


# ---------------------------------------------------------------- a mesh that is not convex
# link0: two tetrahedra 0.4 m apart along x, one mesh (its hull bridges the gap); link1: a ball
# r 0.02. Over the gap at height y the hull distance is y - 0.05 - 0.02, the mesh distance the
# one to the nearest corner (+-0.2, 0.05, 0).
SPLIT_V = np.vstack([TET + [0.2, 0.0, 0.0], TET * [-1.0, 1.0, 1.0] + [-0.2, 0.0, 0.0]])
SPLIT_T = np.vstack([TET_FACES, TET_FACES + 4])


@pytest.fixture()
def split():
    m = _robot(2)
    return CollisionModel(m, [_geom(m, 0, _mesh(SPLIT_V, SPLIT_T)), _geom(m, 1, coal.Sphere(0.02))])


def test_capsule_hull_and_mesh_distances_of_a_split_mesh(split):
    """Ball at (0, 0.1, 0): mesh distance sqrt(0.2^2 + 0.05^2) - 0.02 (the nearest corner), hull
    distance 0.1 - 0.05 - 0.02 = 0.03, capsule distance: the ball centre to the fitted segment
    minus both radii (the capsule of the fit, not the mesh)."""
    c = np.array([0.0, 0.1, 0.0])
    q = _q([0.0, 0.0, 0.0], c, n=2)
    assert split.mesh_distances(q)[0] == pytest.approx(np.hypot(0.2, 0.05) - 0.02, abs=1e-9)
    assert split.hull_distances(q)[0] == pytest.approx(0.03, abs=1e-6)
    fit = split.fits[0]
    assert fit.distance_to_points(SPLIT_V).max() <= 0.0
    w = fit.b - fit.a
    t = np.clip((c - fit.a) @ w / (w @ w), 0.0, 1.0)
    hand = np.linalg.norm(c - fit.a - t * w) - fit.radius - 0.02
    assert split.capsule_distances(q)[0] == pytest.approx(hand, abs=1e-9)
    assert hand < 0.03 - 1e-3  # the capsule is not the hull either


def test_worst_along_uses_the_hulls_unless_exact(split):
    """State 0: ball over the gap (hull 0.03, mesh 0.186); state 1: ball over a corner
    (hull = mesh = 0.12 - 0.05 - 0.02 = 0.05). By the hulls (the default) state 0 is the worst,
    by the meshes state 1; the report is that state's."""
    qs = [_q([0.0, 0.0, 0.0], [0.0, 0.1, 0.0], n=2), _q([0.0, 0.0, 0.0], [0.2, 0.12, 0.0], n=2)]
    i, rep = split.worst_along(qs)
    assert i == 0 and rep.min_distance == pytest.approx(0.03, abs=1e-6)
    i, rep = split.worst_along(qs, exact=True)
    assert i == 1 and rep.min_distance == pytest.approx(0.05, abs=1e-9)
    assert split.mesh_report(qs[0]).min_distance == pytest.approx(np.hypot(0.2, 0.05) - 0.02, abs=1e-9)


def test_worst_along_keeps_the_first_of_equal_states(balls):
    """The same closest state twice: the first one is reported (index 0, not 2)."""
    near = _q([0.0, 0.0, 0.0], [0.25, 0.0, 0.0], [0.5, 0.5, 0.5])
    far = _q([0.0, 0.0, 0.0], [0.4, 0.0, 0.0], [0.5, 0.5, 0.5])
    i, rep = balls.worst_along([near, far, near])
    assert i == 0 and rep.min_distance == pytest.approx(0.05, abs=1e-9) and rep.pair == ("link0", "link1")


# ---------------------------------------------------------------- the pruned exact report
@pytest.fixture
def trio():
    """Three balls r = 0.1 on their own joints, no environment: pairs 01, 02, 12."""
    m = _robot(3)
    return CollisionModel(m, [_geom(m, i, coal.Sphere(0.1)) for i in range(3)])


def _lower_hulls(monkeypatch, cm, delta):
    """Hull distances lowered by ``delta`` per pair (still valid lower bounds of the exact ones)."""
    hull = cm.hull_distances
    monkeypatch.setattr(cm, "hull_distances", lambda q: hull(q) - np.asarray(delta))


def test_report_computes_a_pair_whose_hull_is_within_the_tolerance_of_the_best(trio, monkeypatch):
    """Pair 01 exact 0.2 (hull 1e-4 lower), pair 02 exact 0.199995 (hull 3 um lower, within
    HULL_TOL of 0.2): it must be computed exactly; the report is 0.199995 of pair 02."""
    q = _q([0.0, 0.0, 0.0], [0.4, 0.0, 0.0], [0.0, 0.399995, 0.0], n=3)
    _lower_hulls(monkeypatch, trio, [1e-4, 3e-6, 0.0])
    rep = trio.mesh_report(q)
    assert rep.pair == ("link0", "link2") and rep.min_distance == pytest.approx(0.199995, abs=1e-12)


def test_report_computes_a_pair_whose_hull_is_below_the_limit(trio, monkeypatch):
    """Pair 01 overlaps by 0.01; pair 02's hull says -5 um but it is 3 um apart: computed, it
    is no collision (only pair 01 is)."""
    q = _q([0.0, 0.0, 0.0], [0.19, 0.0, 0.0], [0.0, 0.200003, 0.0], n=3)
    _lower_hulls(monkeypatch, trio, [0.0, 8e-6, 0.0])
    rep = trio.mesh_report(q)
    assert [c[:3] for c in rep.collisions] == [(ROBOT_ROBOT, "link0", "link1")]
    assert rep.collisions[0][3] == pytest.approx(-0.01, abs=1e-12)
    assert rep.by_kind[ROBOT_ROBOT][0] == pytest.approx(-0.01, abs=1e-12)


def test_report_breaks_ties_like_the_exact_distances(trio, monkeypatch):
    """Pairs 01 and 02 both exactly 0.2 apart, pair 01's hull HULL_TOL above (the bound's
    limit): the report is that of all exact distances, the first minimum (pair 01)."""
    q = _q([0.0, 0.0, 0.0], [0.4, 0.0, 0.0], [0.0, 0.4, 0.0], n=3)
    exact = trio.mesh_distances(q)
    assert exact[0] == exact[1]
    _lower_hulls(monkeypatch, trio, [-HULL_TOL, 0.0, 0.0])
    rep = trio.mesh_report(q)
    assert rep.pair == ("link0", "link1") and rep.min_distance == exact[0]
