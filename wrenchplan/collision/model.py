"""The robot's collision model: signed distances of every checked pair, for the optimiser
(fitted capsules, fast) and for the final check (the URDF's collision meshes).

Wiring (issue 12)::

    cm = CollisionModel.from_robot(robot, environment, disabled_pairs=pairs)  # once per task
    cm.capsule_distances(q)        # (n_pairs,) signed distances by the capsules [m]
    cm.clearance_rows(q, 0.02)     # (len(cm.row_kinds),) COBYLA rows, >= 0 when clear
    cm.mesh_report(q)              # ClearanceReport: min distance, closest pair, collisions
    cm.repulsion(q, 0.02, gain)    # (nv,) generalized repulsive force for the PMI IK

Signed distance ``d`` (negative: penetration depth, by GJK/EPA in coal). The capsules contain
the meshes, so ``d_capsule <= d_mesh`` pair by pair. The rows are ``min_kind d - clearance``
for the pairs that may not touch and ``min_kind d + depth`` for the allowed tool contacts
(``depth`` = ``contact_depth``, plus the bar radius for a bar support whose contact point is on
the bar's axis). The repulsion is ``-dU/dq`` of ``U = gain/2 sum (d0 - d)_+^2`` with
``d0 = clearance`` (tool contacts: ``-depth``): ``f = gain sum (d0 - d)_+ J_d^T``, ``J_d = n^T (J_b(p_b) - J_a(p_a))``
the distance gradient from the witness points ``p`` and the unit normal ``n`` (a -> b) [N m].
"""

from __future__ import annotations

import warnings
from typing import Iterable, Optional, Sequence, Tuple

import coal
import numpy as np
import pinocchio as pin

from ..environment import Environment
from .capsule_fit import CapsuleFit, fit_capsule_cached
from .geometry import load_collision_geometry
from .pairs import CONTACT_KINDS, KINDS, ROBOT_ROBOT, SUPPORT_TOOL, TASK_TOOL, Pair, environment_pairs, robot_pairs, tool_bodies
from .report import ClearanceReport
from .repulsion import repulsion_terms
from .shapes import capsule_shape, environment_shape

DEFAULT_CONTACT_DEPTH = 0.005  # [m] how far a tool may indent its own surface


def _vertices(geom) -> Optional[np.ndarray]:
    """Points whose convex hull contains the geometry (``None``: a sphere or capsule, fitted exactly)."""
    if isinstance(geom, (coal.BVHModelOBBRSS, coal.BVHModelOBB)) or hasattr(geom, "vertices"):
        return np.array(geom.vertices(), dtype=float)
    if isinstance(geom, coal.Convex) or hasattr(geom, "points"):
        return np.array(geom.points(), dtype=float)
    if isinstance(geom, coal.Box):
        h = np.asarray(geom.halfSide)
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    if isinstance(geom, coal.Cylinder):
        n = 16
        r = geom.radius / np.cos(np.pi / n)  # circumscribed polygon
        ang = 2 * np.pi * np.arange(n) / n
        ring = np.column_stack([r * np.cos(ang), r * np.sin(ang)])
        return np.vstack([np.column_stack([ring, np.full(n, z)]) for z in (-geom.halfLength, geom.halfLength)])
    return None


def _fit(geom) -> CapsuleFit:
    if isinstance(geom, coal.Sphere):
        return CapsuleFit(np.zeros(3), np.zeros(3), float(geom.radius))
    if isinstance(geom, coal.Capsule):
        return CapsuleFit(np.array([0, 0, -geom.halfLength]), np.array([0, 0, geom.halfLength]), float(geom.radius))
    V = _vertices(geom)
    if V is None or len(V) == 0:
        raise TypeError(f"cannot fit a capsule to {type(geom).__name__}")
    return fit_capsule_cached(V)


#: GJK's tolerance on a hull distance [m]: measured at most 8.3e-7 m above the mesh distance
#: (40 random dual-Panda states, 5482 separated pairs); :meth:`CollisionModel._report_distances`
#: rules a pair out only by more than this
HULL_TOL = 1e-5


def _hull(geom):
    """The convex shape used for penetration depths and hull distances: the mesh's convex hull
    (qhull through coal), or the primitive. Not ``buildConvexRepresentation``, which wraps the
    mesh's own triangles as a "convex": GJK's hill climbing then stalls on its non-convex
    connectivity and overestimated distances by up to 0.2 mm (883 of 6320 pairs on 40 states),
    so the hull distance was no lower bound of the mesh distance."""
    V = _vertices(geom) if isinstance(geom, (coal.BVHModelOBBRSS, coal.BVHModelOBB)) else None
    if V is None:
        return geom
    points = coal.StdVec_Vec3s()
    for v in V:
        points.append(np.asarray(v, dtype=float))
    return coal.Convex.convexHull(points, False, "Qt")


def _fresh_guess_data(gm: pin.GeometryModel) -> pin.GeometryData:
    """``gm.createData()`` with GJK's cached initial guess off: pinocchio enables it, which
    makes a distance depend on the previous query by up to GJK's tolerance (1e-6 m) and the
    solve on the order of earlier calls (the same task solved twice gave other plans)."""
    gd = gm.createData()
    for request in gd.distanceRequests:
        with warnings.catch_warnings():  # coal deprecates the flag but pinocchio still sets it
            warnings.simplefilter("ignore")
            request.enable_cached_gjk_guess = False
        request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
    return gd


class CollisionModel:
    """Collision pairs of a robot in an environment, with capsule and mesh distances.

    Args:
        model: the pinocchio model (its own ``data`` is created here).
        geoms: the robot's collision geometry objects (pinocchio ``GeometryObject``, meshes).
        environment: the support body, task object and obstacles.
        support_frame, task_frame: frame ids of the tools allowed to touch the support body /
            task object (``None``: no allowed contact).
        disabled_pairs: link-name pairs not checked (SRDF ``disable_collisions``); names not in
            the model are ignored (an SRDF may name links the URDF dropped, e.g. fingers).
        contact_depth: allowed indentation of a tool into its own surface [m].
        reason: set when the robot has no collision geometry (the model then checks nothing).
    """

    def __init__(self, model: pin.Model, geoms: Sequence[pin.GeometryObject], environment: Optional[Environment] = None,
                 support_frame: Optional[int] = None, task_frame: Optional[int] = None,
                 disabled_pairs: Iterable[Tuple[str, str]] = (), contact_depth: float = DEFAULT_CONTACT_DEPTH,
                 reason: str = "") -> None:
        self.model = model
        self.data = model.createData()
        self.environment = environment or Environment()
        self.auto_disabled: Tuple[Tuple[str, str], ...] = ()
        self.setup = None  # the automatic pair set-up applied (:func:`.spec_model.collision_model_for_spec`)
        self.ran = bool(geoms) and not reason
        self.reason = reason or ("" if geoms else "the robot has no collision geometry")
        self.depth = {SUPPORT_TOOL: contact_depth + self.environment.support_contact_depth, TASK_TOOL: contact_depth}
        geoms = list(geoms) if self.ran else []
        self.n_robot = len(geoms)
        self.fits = [_fit(g.geometry) for g in geoms]
        self._hulls = [_hull(g.geometry) for g in geoms]
        bodies = self.environment.bodies() if self.ran else ()
        env = [environment_shape(b) for b in bodies]
        self._env_shapes = [s for s, _ in env]
        sup = tool_bodies(model, support_frame) if support_frame is not None else set()
        tsk = tool_bodies(model, task_frame) if task_frame is not None else set()
        n = self.n_robot
        self.pairs: Tuple[Pair, ...] = robot_pairs(model, geoms, disabled_pairs) + environment_pairs(
            model, geoms, [b.name for b in bodies], list(range(n, n + len(bodies))), sup, tsk)
        self.capsule_geometry = self._geometry_model(geoms, env, capsules=True)
        self.mesh_geometry = self._geometry_model(geoms, env, capsules=False)
        self._cgd = _fresh_guess_data(self.capsule_geometry)
        self._mgd = _fresh_guess_data(self.mesh_geometry)
        # the result objects, referenced once (they follow each computeDistances): reading
        # them through the vector wraps every element anew, 4x slower than the distances
        self._c_results = list(self._cgd.distanceResults)
        self._m_results = list(self._mgd.distanceResults)
        self._hull_geometry = None
        kinds = np.array([p.kind for p in self.pairs])
        self.row_kinds: Tuple[str, ...] = tuple(k for k in KINDS if np.any(kinds == k))
        self._kind_idx = {k: np.flatnonzero(kinds == k) for k in self.row_kinds}
        self._offset = np.array([self.depth[k] if k in CONTACT_KINDS else 0.0 for k in self.row_kinds])
        self._is_contact = np.array([k in CONTACT_KINDS for k in self.row_kinds], dtype=bool)
        # per pair: may it not touch at all, and the distance a tool contact may reach (-depth)
        self._free = np.array([p.kind not in CONTACT_KINDS for p in self.pairs], dtype=bool)
        self._contact_d0 = np.array([-self.depth[p.kind] if p.kind in CONTACT_KINDS else 0.0 for p in self.pairs])

    @classmethod
    def from_robot(cls, robot, environment: Optional[Environment] = None, support_frame=None, task_frame=None,
                   disabled_pairs: Iterable[Tuple[str, str]] = (), contact_depth: float = DEFAULT_CONTACT_DEPTH,
                   disable_colliding_at: Optional[np.ndarray] = None) -> "CollisionModel":
        """Build from a :class:`~wrenchplan.model.RobotModel`: the URDF's ``<collision>`` geometry
        through ``pin.buildGeomFromUrdf`` (meshes resolved with ``spec.package_dirs``). Frames
        default to the spec's support and task frames (names or ids). Without collision
        geometry: a warning, and a model whose report says it did not run; a mesh that cannot
        be loaded is an :class:`~wrenchplan.errors.InputError` naming the spec's ``urdf``.

        ``disable_colliding_at``: a reference configuration (e.g. ``pin.neutral``); robot-robot
        pairs in collision there are disabled too (MoveIt's "Default" rule, for a robot without
        an SRDF), listed in :attr:`auto_disabled`, with a warning."""
        m = robot.model
        ids = []
        for f, default in ((support_frame, robot.support_frame), (task_frame, robot.task_frame)):
            ids.append(default if f is None else (robot.frame_id(f) if isinstance(f, str) else int(f)))
        geoms, reason = load_collision_geometry(robot)
        if reason:
            warnings.warn(f"{robot.spec.name}: {reason}; the clearance check cannot run", stacklevel=2)
        disabled_pairs = tuple(disabled_pairs)
        cm = cls(m, geoms, environment, ids[0], ids[1], disabled_pairs, contact_depth, reason)
        if disable_colliding_at is None or not cm.ran:
            return cm
        extra = cm.colliding_links(disable_colliding_at)
        if not extra:
            return cm
        warnings.warn(f"{robot.spec.name}: {len(extra)} link pair(s) in collision at the reference configuration "
                      f"are not checked: {', '.join('/'.join(p) for p in extra)}", stacklevel=2)
        cm = cls(m, geoms, environment, ids[0], ids[1], disabled_pairs + extra, contact_depth, reason)
        cm.auto_disabled = extra
        return cm

    def colliding_links(self, q: np.ndarray) -> Tuple[Tuple[str, str], ...]:
        """Robot-robot link pairs whose meshes touch or overlap at ``q``."""
        d = self.mesh_distances(q) if self.ran else np.zeros(0)
        out = [(p.name_a, p.name_b) for p, di in zip(self.pairs, d) if p.kind == ROBOT_ROBOT and di <= 0.0]
        return tuple(dict.fromkeys(out))

    def _geometry_model(self, geoms, env, capsules: bool) -> pin.GeometryModel:
        gm = pin.GeometryModel()
        for g, fit in zip(geoms, self.fits):
            if capsules:
                shape, local = capsule_shape(fit)
                gm.addGeometryObject(pin.GeometryObject(g.name, g.parentJoint, g.parentFrame, g.placement * local, shape))
            else:
                gm.addGeometryObject(pin.GeometryObject(g.name, g.parentJoint, g.parentFrame, g.placement, g.geometry))
        for (shape, pose), body in zip(env, self.environment.bodies()):
            gm.addGeometryObject(pin.GeometryObject("env:" + body.name, 0, 0, pose, shape))
        for p in self.pairs:
            gm.addCollisionPair(pin.CollisionPair(p.a, p.b))
        assert [(c.first, c.second) for c in gm.collisionPairs] == [(p.a, p.b) for p in self.pairs]
        return gm

    # ------------------------------------------------------------------ queries
    def capsule_distances(self, q: np.ndarray) -> np.ndarray:
        """Signed distance of every pair in :attr:`pairs` by the capsules [m]."""
        if not self.pairs:
            return np.zeros(0)
        pin.computeDistances(self.model, self.data, self.capsule_geometry, self._cgd, np.asarray(q, dtype=float))
        return np.array([r.min_distance for r in self._c_results])

    def clearance_rows(self, q: np.ndarray, clearance: float) -> np.ndarray:
        """Aggregated inequality rows, one per kind in :attr:`row_kinds`, ``>= 0`` when clear:
        ``min d - clearance`` (bodies that may not touch), ``min d + depth`` (tool contacts) [m]."""
        if not self.row_kinds:
            return np.zeros(0)
        d = self.capsule_distances(q)
        mins = np.array([d[self._kind_idx[k]].min() for k in self.row_kinds])
        return mins + np.where(self._is_contact, self._offset, -clearance)

    def mesh_distances(self, q: np.ndarray) -> np.ndarray:
        """Signed distance of every pair by the collision meshes [m]: the exact mesh distance when
        apart, minus the penetration depth of the convex hulls when touching or overlapping."""
        if not self.pairs:
            return np.zeros(0)
        pin.computeDistances(self.model, self.data, self.mesh_geometry, self._mgd, np.asarray(q, dtype=float))
        d = np.array([r.min_distance for r in self._m_results])
        for k in np.flatnonzero(d <= 1e-9):
            d[k] = self._touching(k, d[k])
        return d

    def _touching(self, k: int, d: float) -> float:
        """Pair ``k``'s signed distance from its mesh distance ``d``: ``d`` when apart, minus the
        hulls' penetration depth when touching or overlapping (``d <= 1e-9``)."""
        return min(self._signed(self.pairs[k]), 0.0) if d <= 1e-9 else d

    def _report_distances(self, q: np.ndarray) -> np.ndarray:
        """What :meth:`mesh_report` needs of :meth:`mesh_distances`, for a few pairs' cost: per kind
        the exact mesh distance of every pair whose hull distance (a lower bound, to
        :data:`HULL_TOL`) is below the limit or not above the least exact distance found so far
        (pairs in increasing hull distance); the hull distance elsewhere. So the minima, their pairs and witness points,
        and the collisions are those of the exact distances."""
        q = np.asarray(q, dtype=float)
        d = self.hull_distances(q)
        pin.updateGeometryPlacements(self.model, self.data, self.mesh_geometry, self._mgd, q)
        for kind, idx in self._kind_idx.items():
            limit = -self.depth[kind] if kind in CONTACT_KINDS else 0.0
            best = np.inf
            for k in idx[np.argsort(d[idx], kind="stable")]:
                if d[k] >= limit + HULL_TOL and d[k] > best + HULL_TOL:
                    break
                d[k] = self._touching(k, pin.computeDistance(self.mesh_geometry, self._mgd, int(k)).min_distance)
                best = min(best, d[k])
        return d

    def _signed(self, p: Pair) -> float:
        oMg = self._mgd.oMg
        sb = self._hulls[p.b] if p.b < self.n_robot else self._env_shapes[p.b - self.n_robot]
        ta = coal.Transform3s(oMg[p.a].rotation, oMg[p.a].translation)
        tb = coal.Transform3s(oMg[p.b].rotation, oMg[p.b].translation)
        return float(coal.distance(self._hulls[p.a], ta, sb, tb, coal.DistanceRequest(), coal.DistanceResult()))

    def hull_distances(self, q: np.ndarray) -> np.ndarray:
        """Signed distance of every pair by the meshes' convex hulls [m] (GJK/EPA): about 100x
        cheaper than :meth:`mesh_distances` and never larger (the hulls contain the meshes)."""
        if not self.pairs:
            return np.zeros(0)
        if self._hull_geometry is None:
            gm = pin.GeometryModel()
            for g, h in zip(self.mesh_geometry.geometryObjects, self._hulls + [None] * len(self._env_shapes)):
                gm.addGeometryObject(pin.GeometryObject(g.name, g.parentJoint, g.parentFrame, g.placement,
                                                        g.geometry if h is None else h))
            for p in self.pairs:
                gm.addCollisionPair(pin.CollisionPair(p.a, p.b))
            gd = _fresh_guess_data(gm)
            self._hull_geometry = (gm, gd, list(gd.distanceResults))  # results referenced once, as above
        gm, gd, results = self._hull_geometry
        pin.computeDistances(self.model, self.data, gm, gd, np.asarray(q, dtype=float))
        return np.array([r.min_distance for r in results])

    def mesh_report(self, q: np.ndarray, exact: bool = True) -> ClearanceReport:
        """The final check by the meshes: minimum distance, closest pair, every collision.
        ``exact=False`` uses the convex hulls (conservative, for many states, e.g. along a
        simulated motion); the witness points are then those of the hulls."""
        if not self.ran:
            return ClearanceReport(False, self.reason)
        if not self.pairs:  # checked, and no two bodies can meet
            return ClearanceReport(True, "")
        if not exact:
            d = self.hull_distances(q)
            results = self._hull_geometry[2]
        else:
            d = self._report_distances(q)
            results = self._m_results
        by_kind, collisions = {}, []
        for kind, idx in self._kind_idx.items():
            k = idx[np.argmin(d[idx])]
            by_kind[kind] = (float(d[k]), (self.pairs[k].name_a, self.pairs[k].name_b))
            limit = -self.depth[kind] if kind in CONTACT_KINDS else 0.0
            collisions += [(kind, self.pairs[i].name_a, self.pairs[i].name_b, float(d[i])) for i in idx if d[i] < limit]
        free = self._free
        depth = {k: v for k, v in self.depth.items() if k in self._kind_idx}
        if not free.any():
            return ClearanceReport(True, "", by_kind=by_kind, collisions=tuple(collisions), contact_depth=depth)
        k = int(np.flatnonzero(free)[np.argmin(d[free])])
        res = results[k]
        p = self.pairs[k]
        return ClearanceReport(True, "", float(d[k]), (p.name_a, p.name_b), p.kind,
                               (np.array(res.getNearestPoint1()), np.array(res.getNearestPoint2())),
                               by_kind, tuple(sorted(collisions, key=lambda c: c[3])), depth)

    def worst_along(self, qs: Sequence[np.ndarray], exact: bool = False) -> Tuple[int, ClearanceReport]:
        """The state of a motion ``qs`` (e.g. ``verify --simulate``'s samples) where the bodies
        that may not touch come closest (the deepest penetration first: a negative distance),
        and its report (hulls by default: conservative, ~0.3 ms a state). The tools' own
        contacts do not count: along a simulated motion they are the contact springs."""
        best = None  # an empty motion was not checked; a model without pairs was (nothing is near)
        for i, q in enumerate(qs):
            rep = self.mesh_report(q, exact)
            if not rep.ran:
                return i, rep
            if best is None or rep.min_distance < best[1].min_distance:
                best = (i, rep)
        return best if best is not None else (0, ClearanceReport(False, self.reason))

    def repulsion_terms(self, q: np.ndarray, clearance: float, gain: float) -> Tuple[np.ndarray, np.ndarray]:
        """Repulsive generalized force ``f = -dU/dq`` [N m] and its Gauss-Newton stiffness [N m/rad]
        of ``U = gain/2 sum (d0 - d)_+^2`` by the capsules (:func:`.repulsion.repulsion_terms`)."""
        d = self.capsule_distances(q)
        d0 = np.where(self._free, clearance, self._contact_d0)
        return repulsion_terms(self.model, self.data, self.capsule_geometry, self._c_results,
                               self.pairs, d, d0, np.asarray(q, dtype=float), gain)

    def repulsion(self, q: np.ndarray, clearance: float, gain: float) -> np.ndarray:
        """Repulsive generalized force (nv,) [N m]; see :meth:`repulsion_terms`."""
        return self.repulsion_terms(q, clearance, gain)[0]
