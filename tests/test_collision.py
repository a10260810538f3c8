"""Collision model (issue 12): hand-built collisions named, capsules containing the meshes,
allowed tool contacts, distances against independent references, the IK's repulsion."""

from __future__ import annotations

import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import Delaunay

from wrenchplan.collision import CollisionModel, fit_capsule
from wrenchplan.collision.model import HULL_TOL
from wrenchplan.collision.pairs import ROBOT_OBSTACLE, ROBOT_ROBOT, SUPPORT_TOOL
from wrenchplan.collision.shapes import environment_shape
from wrenchplan.environment import Box, Cylinder, Environment, HalfSpace, Panel, signed_distance_point
from wrenchplan.solve.ik import IKTarget, solve_pmi_ik
from wrenchplan.io.environment_file import read_srdf_disabled_pairs
from wrenchplan.io.robot_file import example_robot_data_share

from conftest import ROOT

SRDF = "example-robot-data/robots/panda_description/srdf/panda.srdf"
L, R = "left_panda_joint", "right_panda_joint"


@pytest.fixture(scope="module")
def srdf_pairs():
    return read_srdf_disabled_pairs(example_robot_data_share() / SRDF, ("left_", "right_"))


@pytest.fixture(scope="module")
def walls(dual_panda, srdf_pairs):
    """The dual Panda between a support wall (x = -0.7) and a task wall (x = 0.85)."""
    env = Environment(HalfSpace([-0.7, 0, 1.5], [-1, 0, 0], "support"), HalfSpace([0.85, -0.05, 1.6], [1, 0, 0], "task"),
                      (Box([0.0, 0.6, 1.2], np.eye(3), [0.1, 0.1, 0.1], "crate"),))
    return CollisionModel.from_robot(dual_panda, env, disabled_pairs=srdf_pairs)


def set_q(model, **joints):
    q = pin.neutral(model.model)
    for name, value in joints.items():
        q[model.model.joints[model.model.getJointId(name)].idx_q] = value
    return q


def world_vertices(cm, q, link):
    """Mesh vertices of ``link`` in the world at ``q`` (independent of coal's distance code)."""
    pin.framesForwardKinematics(cm.model, cm.data, q)
    for g in cm.mesh_geometry.geometryObjects:
        if cm.model.frames[g.parentFrame].name == link:
            M = cm.data.oMi[g.parentJoint] * g.placement
            return np.array(g.geometry.vertices()) @ M.rotation.T + M.translation
    raise KeyError(link)


def test_pairs_exclude_adjacent_and_srdf_links(walls):
    names = {frozenset((p.name_a, p.name_b)) for p in walls.pairs if p.kind == ROBOT_ROBOT}
    assert frozenset(("left_panda_link3", "left_panda_link4")) not in names  # adjacent
    assert frozenset(("left_panda_hand", "left_panda_link6")) not in names  # same rigid body as link7 + one joint
    assert frozenset(("left_panda_link5", "left_panda_link7")) not in names  # SRDF "Default"
    assert frozenset(("left_panda_link0", "right_panda_link0")) not in names  # one rigid torso
    assert frozenset(("left_panda_link1", "right_panda_link0")) in names  # not adjacent: other arm
    assert frozenset(("left_panda_link2", "left_panda_link5")) in names
    assert sum(p.name_a.startswith("left") != p.name_b.startswith("left") for p in walls.pairs
               if p.kind == ROBOT_ROBOT) == 9 * 9 - 1  # every inter-arm pair but the torso's
    tools = {(p.name_a, p.name_b, p.kind) for p in walls.pairs if p.kind.endswith("tool")}
    assert tools == {("left_panda_hand", "support", "support-tool"), ("right_panda_hand", "task", "task-tool")}


def test_arms_folded_into_each_other_are_rejected_with_the_pair(walls, dual_panda):
    model = walls
    q = set_q(dual_panda, **{R + "1": 2.0, R + "2": 1.3, R + "4": -0.3, L + "1": -2.0, L + "2": 1.3, L + "4": -0.3})
    rep = model.mesh_report(q)
    assert rep.ran and not rep.collision_free and not rep.clear(0.02)
    worst = rep.collisions[0]
    assert worst[0] == ROBOT_ROBOT and {worst[1], worst[2]} == {"left_panda_link5", "right_panda_link5"}
    assert worst[3] < -0.05
    assert "left_panda_link5" in rep.summary() and "COLLISION" in rep.summary()
    # independent: vertices of one mesh lie inside the other's convex hull
    inside = Delaunay(world_vertices(model, q, "left_panda_link5")).find_simplex(world_vertices(model, q, "right_panda_link5"))
    assert np.any(inside >= 0)
    assert model.clearance_rows(q, 0.02)[model.row_kinds.index(ROBOT_ROBOT)] < -0.05
    i, worst_state = model.worst_along([pin.neutral(model.model), q, pin.neutral(model.model)])
    assert i == 1 and not worst_state.collision_free


def test_arm_through_the_support_wall_is_rejected(dual_panda, srdf_pairs):
    q = set_q(dual_panda, **{L + "2": 1.2, L + "4": -0.5, L + "6": 2.5})
    cm = CollisionModel.from_robot(dual_panda, Environment(HalfSpace([-1.1, 0, 0], [-1, 0, 0], "support")), disabled_pairs=srdf_pairs)
    rep = cm.mesh_report(q)
    assert not rep.collision_free and rep.kind == "robot-support" and rep.pair[1] == "support"
    # a half-space's mesh distance is exact at a vertex: compare with the vertices
    hs = cm.environment.support
    for link in ("left_panda_link6", "left_panda_link7"):
        k = next(i for i, p in enumerate(cm.pairs) if p.name_a == link and p.name_b == "support")
        ref = min(signed_distance_point(hs, v) for v in world_vertices(cm, q, link))
        assert cm.mesh_distances(q)[k] == pytest.approx(ref, abs=1e-6)


def test_allowed_tool_contact_is_not_a_collision(dual_panda, srdf_pairs):
    q = set_q(dual_panda, **{L + "2": 1.2, L + "4": -0.5, L + "6": 2.5})
    x_hand = world_vertices(CollisionModel.from_robot(dual_panda, None), q, "left_panda_hand")[:, 0].min()
    touching = HalfSpace([x_hand + 0.003, 0, 0], [-1, 0, 0], "support")  # hand 3 mm into the wall
    cm = CollisionModel.from_robot(dual_panda, Environment(touching), disabled_pairs=srdf_pairs)
    rep = cm.mesh_report(q)
    assert rep.collision_free, rep.collisions
    assert rep.by_kind[SUPPORT_TOOL][0] == pytest.approx(-0.003, abs=1e-6)
    assert rep.by_kind["robot-support"][0] > 0.02  # link7 stays clear
    assert cm.clearance_rows(q, 0.02)[cm.row_kinds.index(SUPPORT_TOOL)] > -0.003  # capsule, within depth 5 mm
    # the same wall as an obstacle, or the hand pushed 20 mm in: collisions naming the hand
    as_obstacle = CollisionModel.from_robot(dual_panda, Environment(obstacles=(HalfSpace(touching.point, touching.normal, "wall"),)),
                                            disabled_pairs=srdf_pairs).mesh_report(q)
    assert (ROBOT_OBSTACLE, "left_panda_hand", "wall") in {c[:3] for c in as_obstacle.collisions}
    deep = CollisionModel.from_robot(dual_panda, Environment(HalfSpace([x_hand + 0.02, 0, 0], [-1, 0, 0], "support")),
                                     disabled_pairs=srdf_pairs).mesh_report(q)
    assert (SUPPORT_TOOL, "left_panda_hand", "support") in {c[:3] for c in deep.collisions}


def test_capsules_contain_the_meshes(walls, dual_panda):
    for fit, g in zip(walls.fits, walls.mesh_geometry.geometryObjects):
        V = np.array(g.geometry.vertices())
        assert fit.distance_to_points(V).max() <= 0.0
        assert fit.volume < 4.0 / 3.0 * np.pi * (0.5 * np.ptp(V, axis=0).max()) ** 3 * 3  # not a loose ball
    rng = np.random.default_rng(3)
    lo, hi = dual_panda.q_lower, dual_panda.q_upper
    for i in range(16):  # the hulls are real hulls: a wrapped mesh overestimated by up to 0.2 mm
        q = rng.uniform(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)) if i < 6 else \
            np.clip(pin.neutral(dual_panda.model) + rng.normal(0, 0.8, dual_panda.nv), lo, hi)
        dc, dh, dm = walls.capsule_distances(q), walls.hull_distances(q), walls.mesh_distances(q)
        assert np.all(dc <= dh + 1e-6), np.max(dc - dh)
        assert np.all(dh <= dm + HULL_TOL), np.max(dh - dm)
        assert walls.mesh_report(q, exact=False).min_distance <= walls.mesh_report(q).min_distance + 1e-6


def test_fit_capsule_of_a_segment_of_points():
    P = np.array([[0, 0, 0], [0, 0, 1.0], [0.1, 0, 0.5], [-0.1, 0, 0.5], [0, 0.1, 0.2]])
    fit = fit_capsule(P)
    assert fit.distance_to_points(P).max() <= 0
    assert fit.radius == pytest.approx(0.1, abs=2e-3)


@pytest.mark.parametrize("body", [
    HalfSpace([0.1, 0.2, 0.3], [1, 1, 0]),
    Box([0.1, 0, 0.2], pin.rpy.rpyToMatrix(0.3, -0.2, 0.5), [0.2, 0.1, 0.3]),
    Panel([0, 0, 0], [0, 0, 1], [1, 0, 0], (-0.2, 0.4), (-0.1, 0.3), 0.05),
    Cylinder([0, 0, 0], [0.3, 0.2, 0.1], 0.1),
    Cylinder([0, 0, 0], [0.3, 0.2, 0.1], 0.1, capped=True),
])
def test_environment_shapes_match_point_distances(body):
    """The coal shape of every body agrees with the closed-form point distance."""
    shape, pose = environment_shape(body)
    rng = np.random.default_rng(0)
    ball = coal.Sphere(1e-6)
    for x in rng.uniform(-0.6, 0.6, (30, 3)):
        d = coal.distance(ball, coal.Transform3s(np.eye(3), x), shape, coal.Transform3s(pose.rotation, pose.translation),
                          coal.DistanceRequest(), coal.DistanceResult())
        assert d + 1e-6 == pytest.approx(signed_distance_point(body, x), abs=2e-4)


def test_repulsion_is_minus_the_gradient_of_the_potential(walls, dual_panda):
    q = set_q(dual_panda, **{L + "2": 1.2, L + "4": -0.5, L + "6": 2.5, R + "2": 0.8, R + "4": -1.0})
    clearance, gain = 0.35, 100.0
    f = walls.repulsion(q, clearance, gain)
    d0 = np.array([-walls.depth[p.kind] if p.kind.endswith("tool") else clearance for p in walls.pairs])

    def U(x):
        return 0.5 * gain * np.sum(np.maximum(d0 - walls.capsule_distances(x), 0.0) ** 2)

    assert U(q) > 0
    h = 1e-6
    grad = np.array([(U(q + h * e) - U(q - h * e)) / (2 * h) for e in np.eye(dual_panda.nv)])
    assert np.allclose(f, -grad, atol=1e-4 * np.abs(grad).max())


def test_ik_with_repulsion_ends_clear(walls, dual_panda):
    """bilateral_II's targets from the mid-range seed: the plain IK puts the left arm through
    the support wall; with the repulsion it reaches the same targets clear."""
    targets = [IKTarget(dual_panda.task_frame, np.array([0.85, -0.05, 1.6]), None, "task"),
               IKTarget(dual_panda.support_frame, np.array([-0.7, 0.0, 1.5]), None, "support")]
    q0 = 0.5 * (dual_panda.q_lower + dual_panda.q_upper)
    q0[dual_panda.flex_idx] = 0.0
    plain = solve_pmi_ik(dual_panda, targets, q0, tol=1e-5)
    assert plain.success and plain.clearance_margin is None
    assert not walls.mesh_report(plain.q).collision_free
    pushed = solve_pmi_ik(dual_panda, targets, q0, tol=1e-5, collision=walls, clearance=0.02)
    assert pushed.success
    rep = walls.mesh_report(pushed.q)
    assert rep.collision_free and rep.min_distance >= 0.02, rep.summary()


def test_robot_without_collision_geometry_says_so(tiny):
    with pytest.warns(UserWarning, match="clearance check cannot run"):
        cm = CollisionModel.from_robot(tiny, Environment(HalfSpace([0, 0, 0], [1, 0, 0], "support")))
    rep = cm.mesh_report(np.zeros(tiny.nv))
    assert not rep.ran and not rep.collision_free and not rep.clear(0.0)
    assert "no <collision> geometry" in rep.reason and "not checked" in rep.summary()
    assert cm.clearance_rows(np.zeros(tiny.nv), 0.02).size == 0
    assert np.all(cm.repulsion(np.zeros(tiny.nv), 0.02, 1e3) == 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pin.framesForwardKinematics(tiny.model, tiny.data, np.zeros(tiny.nv))
        target = IKTarget(tiny.task_frame, tiny.data.oMf[tiny.task_frame].translation.copy(), None, "task")
        assert solve_pmi_ik(tiny, [target], np.zeros(tiny.nv), max_steps=5, collision=cm).clearance_margin is None


def test_pairs_colliding_at_a_reference_configuration_can_be_disabled(dual_panda, srdf_pairs):
    """Without the SRDF the Panda's link5 touches its hand at q = 0 (the SRDF's "Default" pairs)."""
    q = pin.neutral(dual_panda.model)
    bare = CollisionModel.from_robot(dual_panda, None)
    assert {"left_panda_link5", "left_panda_hand"} in [set(p) for p in bare.colliding_links(q)]
    with pytest.warns(UserWarning, match="not checked"):
        auto = CollisionModel.from_robot(dual_panda, None, disable_colliding_at=q)
    assert auto.mesh_report(q).collision_free and ("left_panda_link5", "left_panda_hand") in auto.auto_disabled
    assert set(map(frozenset, auto.auto_disabled)) <= set(map(frozenset, srdf_pairs))  # the SRDF disables them too


def test_distances_do_not_depend_on_earlier_queries(dual_panda):
    # pinocchio turns on GJK's cached guess; with it a capsule-cylinder distance depended on
    # the previous query by up to GJK's tolerance (1e-6 m), and the same task solved twice in
    # one process gave other plans
    from wrenchplan.collision.clearance import collision_model
    from wrenchplan.io.task_file import read_task

    task = read_task(ROOT / "tasks" / "extra" / "impossible_wrist.yaml")
    cm = collision_model(dual_panda, task)
    q0 = pin.neutral(dual_panda.model)
    first = cm.capsule_distances(q0).copy()
    rng = np.random.default_rng(0)
    for _ in range(20):
        cm.capsule_distances(q0 + 0.3 * rng.standard_normal(len(q0)))
    np.testing.assert_array_equal(cm.capsule_distances(q0), first)


@pytest.mark.parametrize("loosen", [0.0, 0.3])
def test_mesh_report_equals_the_report_of_every_exact_distance(walls, dual_panda, monkeypatch, loosen):
    # mesh_report computes exact mesh distances only where the hull lower bound cannot rule a
    # pair out; its minima, pairs, witness points and collisions must be those of all of them,
    # also with a looser lower bound (hull distances lowered by up to `loosen` m)
    from wrenchplan.collision.pairs import CONTACT_KINDS

    rng = np.random.default_rng(5)
    hull = walls.hull_distances
    monkeypatch.setattr(walls, "hull_distances", lambda q: hull(q) - loosen * rng.uniform(0, 1, len(walls.pairs)))
    lo, hi = dual_panda.q_lower, dual_panda.q_upper
    n_collisions = 0
    for i in range(12):
        q = np.clip(pin.neutral(dual_panda.model) + rng.normal(0, 0.9 if i % 2 else 0.3, dual_panda.nv), lo, hi)
        rep = walls.mesh_report(q)
        d = walls.mesh_distances(q)
        expected = set()
        for kind in {p.kind for p in walls.pairs}:
            idx = [k for k, p in enumerate(walls.pairs) if p.kind == kind]
            k = idx[int(np.argmin(d[idx]))]
            assert rep.by_kind[kind] == (d[k], (walls.pairs[k].name_a, walls.pairs[k].name_b))
            limit = -walls.depth[kind] if kind in CONTACT_KINDS else 0.0
            expected |= {(kind, walls.pairs[j].name_a, walls.pairs[j].name_b, d[j]) for j in idx if d[j] < limit}
        assert set(rep.collisions) == expected
        n_collisions += len(expected)
        free = [k for k, p in enumerate(walls.pairs) if p.kind not in CONTACT_KINDS]
        k = free[int(np.argmin(d[free]))]
        assert rep.min_distance == d[k] and rep.pair == (walls.pairs[k].name_a, walls.pairs[k].name_b)
        res = walls._mgd.distanceResults[k]
        np.testing.assert_array_equal(rep.points[0], res.getNearestPoint1())
    assert n_collisions > 5  # the random states do collide


def test_ik_out_of_reach_stops_once_the_error_levels_off(walls, dual_panda, monkeypatch):
    """A wall point beyond the left-low corner of the reach (the shipped map's corner): the
    arm creeps against the repulsion without getting closer; the stall rule ends the run long
    before the step budget, at the error the full run reaches (to 2 %)."""
    import wrenchplan.solve.ik as ik

    targets = [IKTarget(dual_panda.task_frame, np.array([0.85, -0.9, 0.8]), None, "task"),
               IKTarget(dual_panda.support_frame, np.array([-0.7, 0.0, 1.5]), None, "support")]
    q0 = 0.5 * (dual_panda.q_lower + dual_panda.q_upper)
    q0[dual_panda.flex_idx] = 0.0
    kw = dict(tol=1e-5, max_steps=4000, collision=walls, clearance=0.02)
    stopped = solve_pmi_ik(dual_panda, targets, q0, **kw)
    assert not stopped.success and stopped.iterations < 1500
    monkeypatch.setattr(ik, "STALL_STEPS", 10**6)  # no stall rule: the whole budget
    full = solve_pmi_ik(dual_panda, targets, q0, **kw)
    assert full.iterations > 2 * stopped.iterations
    assert stopped.errors["task"] == pytest.approx(full.errors["task"], rel=2e-2)
    assert stopped.errors["task"] > 0.05  # out of reach, not a slow convergence cut short
