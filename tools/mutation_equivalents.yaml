# Equivalent mutants of tools/mutation.py: mutants that compute the same thing as the code, so no
# test can kill them. One entry each: the module, the mutated function, the changed line before
# and after (as `mutmut show` prints them, stripped) and why the two are the same.
- module: wrenchplan/statics/analysis.py
  function: analyze_state
  from: K_geo, maps = linearize(model, q, f_c0, f_e0, state.K_a, task.task_rows, rows, check=False)
  to: K_geo, maps = linearize(model, q, f_c0, f_e0, state.K_a, task.task_rows, rows, check=None)
  why: 'check=None instead of check=False: linearize passes check unchanged to compute_stiffness_maps, which passes
    it unchanged to _solve, whose only use of it is `if check:`; None and False are both falsy, so the condition
    test is skipped in both and every result (maps, exceptions) is identical.'
- module: wrenchplan/statics/analysis.py
  function: torque_overload
  from: ratio = np.abs(np.asarray(tau_a, dtype=float) - mid) / half
  to: ratio = np.abs(np.asarray(tau_a, dtype=None) - mid) / half
  why: 'dtype=None instead of dtype=float: the converted tau_a is only used in `np.asarray(tau_a) - mid`, and mid
    = 0.5 * (model.tau_max + model.tau_min) is a float64 array (the model''s limits are built with dtype=float),
    so the difference is float64 for any real-valued input (int, bool, float32 or float64 arrays and lists are promoted
    to the same float64 values); the returned torque is float(tau_a[k]) of the original argument either way. The
    ratio values and the argmax are bitwise identical.'
- module: wrenchplan/statics/analysis.py
  function: torque_overload
  from: ratio = np.abs(np.asarray(tau_a, dtype=float) - mid) / half
  to: ratio = np.abs(np.asarray(tau_a, ) - mid) / half
  why: 'dtype argument removed (np.asarray(tau_a)): the same as dtype=None (numpy''s default); the result is promoted
    to float64 by the subtraction of the float64 array mid, so ratio, argmax and the returned values are bitwise
    identical for every real-valued input.'
- module: wrenchplan/collision/model.py
  function: _fresh_guess_data
  from: request.enable_cached_gjk_guess = False
  to: request.enable_cached_gjk_guess = None
  why: 'Boost.Python converts None to the C++ bool false for this property (checked: after `request.enable_cached_gjk_guess
    = None` the request reads back False), so the requests are configured identically.'
- module: wrenchplan/collision/model.py
  function: _hull
  from: return coal.Convex.convexHull(points, False, "Qt")
  to: return coal.Convex.convexHull(points, None, "Qt")
  why: 'keepTriangles=None is converted to false by Boost.Python: the same call as False (checked: a ConvexBase
    with the same points, and 0 bit differences in 3000 random distance queries against spheres, boxes, half-spaces
    and itself; 400 random Panda hull pairs bit-identical).'
- module: wrenchplan/collision/model.py
  function: _hull
  from: return coal.Convex.convexHull(points, False, "Qt")
  to: return coal.Convex.convexHull(points, True, "Qt")
  why: 'The qhull command is "Qt" either way, so qhull returns the same vertices, neighbours, normals and offsets
    (coal''s ConvexBase::convexHull); keepTriangles=True only also stores the triangle list (a Convex<Triangle>,
    node type GEOM_CONVEX like ConvexBase), which coal''s GJK/EPA distance never reads. Checked: 0 bit differences
    over 400 random Panda hull pairs and 2x3000 random queries on a cube hull and a random point hull.'
- module: wrenchplan/collision/model.py
  function: _hull
  from: points.append(np.asarray(v, dtype=float))
  to: points.append(np.asarray(v, dtype=None))
  why: 'v is a row of a float64 array (_vertices returns dtype=float), so np.asarray(v) is already float64: identical
    points.'
- module: wrenchplan/collision/model.py
  function: _hull
  from: points.append(np.asarray(v, dtype=float))
  to: points.append(np.asarray(v, ))
  why: 'v is a row of a float64 array (_vertices returns dtype=float), so np.asarray(v) is already float64: identical
    points.'
- module: wrenchplan/collision/model.py
  function: _vertices
  from: return np.array(geom.vertices(), dtype=float)
  to: return np.array(geom.vertices(), )
  why: coal's BVHModel.vertices() returns a float64 numpy array (Vec3s = double) for every coal BVH type, so omitting
    dtype gives the same float64 array.
- module: wrenchplan/collision/model.py
  function: _vertices
  from: return np.array(geom.points(), dtype=float)
  to: return np.array(geom.points(), dtype=None)
  why: coal's ConvexBase.points() returns a float64 numpy array (Vec3s = double), so dtype=None gives the same float64
    array.
- module: wrenchplan/collision/model.py
  function: _vertices
  from: return np.array(geom.points(), dtype=float)
  to: return np.array(geom.points(), )
  why: coal's ConvexBase.points() returns a float64 numpy array (Vec3s = double), so omitting dtype gives the same
    float64 array.
- module: wrenchplan/collision/model.py
  function: _vertices
  from: return np.array(geom.vertices(), dtype=float)
  to: return np.array(geom.vertices(), dtype=None)
  why: coal's BVHModel.vertices() returns a float64 numpy array (Vec3s = double) for every coal BVH type, so dtype=None
    gives the same float64 array.
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self._offset = np.array([self.depth[k] if k in CONTACT_KINDS else 0.0 for k in self.row_kinds])
  to: self._offset = np.array([self.depth[k] if k in CONTACT_KINDS else 1.0 for k in self.row_kinds])
  why: '_offset is read only in clearance_rows as np.where(self._is_contact, self._offset, -clearance): its entries
    for non-contact kinds (the 0.0/1.0 changed here) are never selected.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self._is_contact = np.array([k in CONTACT_KINDS for k in self.row_kinds], dtype=bool)
  to: self._is_contact = np.array([k in CONTACT_KINDS for k in self.row_kinds], dtype=None)
  why: 'The list holds Python bools, so numpy infers dtype bool for a non-empty list; the empty case (no row kinds)
    is never read: clearance_rows returns np.zeros(0) first when row_kinds is empty.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self._is_contact = np.array([k in CONTACT_KINDS for k in self.row_kinds], dtype=bool)
  to: self._is_contact = np.array([k in CONTACT_KINDS for k in self.row_kinds], )
  why: 'The list holds Python bools, so numpy infers dtype bool for a non-empty list; the empty case (no row kinds)
    is never read: clearance_rows returns np.zeros(0) first when row_kinds is empty.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self._free = np.array([p.kind not in CONTACT_KINDS for p in self.pairs], dtype=bool)
  to: self._free = np.array([p.kind not in CONTACT_KINDS for p in self.pairs], dtype=None)
  why: 'The list holds Python bools, so numpy infers dtype bool whenever there is a pair; with no pair the empty
    float array behaves identically in its two uses: `free.any()` is False (mesh_report takes the same early return)
    and np.where on an empty condition gives the same empty d0 in repulsion_terms.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self._free = np.array([p.kind not in CONTACT_KINDS for p in self.pairs], dtype=bool)
  to: self._free = np.array([p.kind not in CONTACT_KINDS for p in self.pairs], )
  why: 'The list holds Python bools, so numpy infers dtype bool whenever there is a pair; with no pair the empty
    float array behaves identically in its two uses: `free.any()` is False (mesh_report takes the same early return)
    and np.where on an empty condition gives the same empty d0 in repulsion_terms.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self._contact_d0 = np.array([-self.depth[p.kind] if p.kind in CONTACT_KINDS else 0.0 for p in self.pairs])
  to: self._contact_d0 = np.array([-self.depth[p.kind] if p.kind in CONTACT_KINDS else 1.0 for p in self.pairs])
  why: '_contact_d0 is read only in repulsion_terms as np.where(self._free, clearance, self._contact_d0): its entries
    for free pairs (the 0.0/1.0 changed here) are never selected.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.__init__
  from: self.mesh_geometry = self._geometry_model(geoms, env, capsules=False)
  to: self.mesh_geometry = self._geometry_model(geoms, env, capsules=None)
  why: _geometry_model tests `if capsules:`; None is falsy like False, so the mesh geometry model is built identically.
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: pin.updateGeometryPlacements(self.model, self.data, self.mesh_geometry, self._mgd, q)
  to: pin.updateGeometryPlacements(self.model, self.data, self.mesh_geometry, self._mgd, )
  why: hull_distances(q) has just run pin.computeDistances(model, self.data, ..., q), which runs the forward kinematics
    of self.data at q; the 4-argument updateGeometryPlacements uses those data.oMi, so the mesh placements are the
    same as with q (with no pair hull_distances does not run kinematics, but then the loop over kinds is empty and
    no placement is read).
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: limit = -self.depth[kind] if kind in CONTACT_KINDS else 0.0
  to: limit = +self.depth[kind] if kind in CONTACT_KINDS else 0.0
  why: 'The pruning then breaks later (d >= +depth + tol implies d >= -depth + tol), so it computes a superset (a
    longer prefix) of the exact distances. Every pair the original skips has hull d >= limit + HULL_TOL and d >
    best + HULL_TOL, hence (hull <= exact + HULL_TOL) exact >= limit and exact > best: computing it changes neither
    a kind''s minimum, its pair and witness points, nor the collision list. mesh_report''s own limit is unchanged,
    so the report is identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: limit = -self.depth[kind] if kind in CONTACT_KINDS else 0.0
  to: limit = -self.depth[kind] if kind in CONTACT_KINDS else 1.0
  why: The pruning then breaks later for the non-contact kinds (d >= 1 + tol implies d >= 0 + tol), so it computes
    a superset of the exact distances; each pair the original skips has exact >= 0 and exact > best (hull <= exact
    + HULL_TOL), so the minimum, its pair/witness points and the collisions of mesh_report (whose own limit 0.0
    is unchanged) are identical.
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: 'for k in idx[np.argsort(d[idx], kind="stable")]:'
  to: 'for k in idx[np.argsort(d[idx], kind=None)]:'
  why: 'Only the order among pairs of equal hull distance can change. Such a tie group is always processed all-or-nothing:
    the break test is the same for each member (same d, and the running best can only drop below d - HULL_TOL through
    a member, which the bound hull <= exact + HULL_TOL forbids), so the same exact distances are computed and the
    report is identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: 'for k in idx[np.argsort(d[idx], kind="stable")]:'
  to: 'for k in idx[np.argsort(d[idx], )]:'
  why: 'Only the order among pairs of equal hull distance can change. Such a tie group is always processed all-or-nothing:
    the break test is the same for each member (same d, and the running best can only drop below d - HULL_TOL through
    a member, which the bound hull <= exact + HULL_TOL forbids), so the same exact distances are computed and the
    report is identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: 'for k in idx[np.argsort(d[idx], kind="stable")]:'
  to: 'for k in idx[np.argsort(d[idx], kind="STABLE")]:'
  why: numpy accepts "STABLE" (no error, checked); whatever sort it selects, only the order among equal hull distances
    can change, and a tie group is processed all-or-nothing (same d in every break test, the running best cannot
    fall below d - HULL_TOL within the group), so the same exact distances are computed and the report is identical.
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: q = np.asarray(q, dtype=float)
  to: q = np.asarray(q, dtype=None)
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical. (q goes to hull_distances, which converts it again, and to updateGeometryPlacements.)'
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: 'if d[k] >= limit + HULL_TOL and d[k] > best + HULL_TOL:'
  to: 'if d[k] > limit + HULL_TOL and d[k] > best + HULL_TOL:'
  why: Differs only when d == limit + HULL_TOL exactly, where the mutant computes a pair the original skips; that
    pair has exact >= d - HULL_TOL = limit (no collision, the report tests d < limit) and exact > best (it also
    satisfied d > best + HULL_TOL), so the report's minima, pairs, points and collisions are identical.
- module: wrenchplan/collision/model.py
  function: CollisionModel._report_distances
  from: q = np.asarray(q, dtype=float)
  to: q = np.asarray(q, )
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical. (q goes to hull_distances, which converts it again, and to updateGeometryPlacements.)'
- module: wrenchplan/collision/model.py
  function: CollisionModel.capsule_distances
  from: pin.computeDistances(self.model, self.data, self.capsule_geometry, self._cgd, np.asarray(q, dtype=float))
  to: pin.computeDistances(self.model, self.data, self.capsule_geometry, self._cgd, np.asarray(q, dtype=None))
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.capsule_distances
  from: pin.computeDistances(self.model, self.data, self.capsule_geometry, self._cgd, np.asarray(q, dtype=float))
  to: pin.computeDistances(self.model, self.data, self.capsule_geometry, self._cgd, np.asarray(q, ))
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.colliding_links
  from: d = self.mesh_distances(q) if self.ran else np.zeros(0)
  to: d = self.mesh_distances(q) if self.ran else np.zeros(1)
  why: 'The else branch runs only when the model did not run, and then it has no geometry and so no pair: zip(self.pairs,
    d) is empty for np.zeros(0) and np.zeros(1) alike, the result is () either way.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.hull_distances
  from: gm.addGeometryObject(pin.GeometryObject(g.name, g.parentJoint, g.parentFrame, g.placement,
  to: gm.addGeometryObject(pin.GeometryObject(g.name, g.parentJoint, g.placement,
  why: The reduced constructor (name, parent_joint, placement, geometry) keeps the joint, placement and shape and
    only leaves parentFrame at its default; pinocchio places a geometry by parentJoint and placement alone, and
    the private hull GeometryModel's parentFrame is never read (only its distance results are), so every hull distance
    is identical.
- module: wrenchplan/collision/model.py
  function: CollisionModel.hull_distances
  from: pin.computeDistances(self.model, self.data, gm, gd, np.asarray(q, dtype=float))
  to: pin.computeDistances(self.model, self.data, gm, gd, np.asarray(q, dtype=None))
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.hull_distances
  from: pin.computeDistances(self.model, self.data, gm, gd, np.asarray(q, dtype=float))
  to: pin.computeDistances(self.model, self.data, gm, gd, np.asarray(q, ))
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.mesh_distances
  from: pin.computeDistances(self.model, self.data, self.mesh_geometry, self._mgd, np.asarray(q, dtype=float))
  to: pin.computeDistances(self.model, self.data, self.mesh_geometry, self._mgd, np.asarray(q, dtype=None))
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.mesh_distances
  from: pin.computeDistances(self.model, self.data, self.mesh_geometry, self._mgd, np.asarray(q, dtype=float))
  to: pin.computeDistances(self.model, self.data, self.mesh_geometry, self._mgd, np.asarray(q, ))
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical.'
- module: wrenchplan/collision/model.py
  function: CollisionModel.mesh_distances
  from: 'for k in np.flatnonzero(d <= 1e-9):'
  to: 'for k in np.flatnonzero(d <= 1.000000001):'
  why: Pairs with 1e-9 < d <= 1.000000001 now also go through _touching(k, d[k]), which returns d unchanged for
    d > 1e-9 (its own test d <= 1e-9), so d is identical.
- module: wrenchplan/collision/model.py
  function: CollisionModel.mesh_report
  from: return ClearanceReport(True, "", by_kind=by_kind, collisions=tuple(collisions), contact_depth=depth)
  to: return ClearanceReport(True, by_kind=by_kind, collisions=tuple(collisions), contact_depth=depth)
  why: ClearanceReport's reason defaults to "", so omitting the positional "" builds the identical report.
- module: wrenchplan/collision/model.py
  function: CollisionModel.repulsion_terms
  from: self.pairs, d, d0, np.asarray(q, dtype=float), gain)
  to: self.pairs, d, d0, np.asarray(q, dtype=None), gain)
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical. (q goes to pin.computeJointJacobians.)'
- module: wrenchplan/collision/model.py
  function: CollisionModel.repulsion_terms
  from: self.pairs, d, d0, np.asarray(q, dtype=float), gain)
  to: self.pairs, d, d0, np.asarray(q, ), gain)
  why: 'q is a real configuration vector; pinocchio (eigenpy) converts an int32/int64/float32 array or a list to
    the double vector exactly (checked: computeDistances, updateGeometryPlacements, computeJointJacobians give the
    same placements for int64, int32, float32 and float64 q), and a float64 q is passed unchanged either way, so
    every distance and result is bit-identical. (q goes to pin.computeJointJacobians.)'
- module: wrenchplan/solve/config_problem.py
  function: initial_contact_force
  from: f_c = -np.linalg.lstsq(A, tau0[m.flex_idx], rcond=None)[0] if len(m.flex_idx) else np.zeros(problem.n_c)
  to: f_c = -np.linalg.lstsq(A, tau0[m.flex_idx], )[0] if len(m.flex_idx) else np.zeros(problem.n_c)
  why: 'The project pins numpy==2.4.6 (pyproject.toml), where the signature is np.linalg.lstsq(a, b, rcond=None):
    since NumPy 2.0 the default of rcond is None (machine precision times max(M, N)). Dropping the explicit rcond=None
    passes the same value, so the solution is bit-identical.'
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.bounds
  from: return (np.concatenate([m.q_lower, -big * np.ones(self.n_c)]),
  to: return (np.concatenate([m.q_lower, -big / np.ones(self.n_c)]),
  why: 'np.ones(n_c) holds exact 1.0 entries, and in IEEE arithmetic -big * 1.0 and -big / 1.0 are both exactly
    -big (-10.0): the lower bound array is bit-identical.'
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.bounds
  from: np.concatenate([m.q_upper, big * np.ones(self.n_c)]))
  to: np.concatenate([m.q_upper, big / np.ones(self.n_c)]))
  why: 'np.ones(n_c) holds exact 1.0 entries, and in IEEE arithmetic big * 1.0 and big / 1.0 are both exactly big
    (10.0): the upper bound array is bit-identical.'
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.cost
  from: 'if o.w_geo > 0:'
  to: 'if o.w_geo >= 0:'
  why: 'The weight is parsed with low=0 (task_file.py: w.number(''geo'', ..., low=0)), so w_geo >= 0 and the two
    conditions differ only at w_geo == 0. There the mutant adds 0.0 * sum(Kg**2): Kg is finite for a finite q (computeStaticTorqueDerivatives
    / gravity derivatives), so the product is (+/-)0.0 and value + 0.0 == value exactly. Its only other effect is
    a kinematics pass at ev.q in model.data, which no caller reads afterwards without running its own pass first
    (_statics, equality_jacobian and initial_contact_force each start with one).'
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.equality_jacobian
  from: Je = m.current_jacobian(m.task_frame, 6)
  to: Je = m.current_jacobian(m.task_frame, None)
  why: pin.getFrameJacobian returns the full 6 x nv frame Jacobian, and current_jacobian returns np.array(J[:rows]);
    for a 6-row array J[:6], J[:7], J[:None] and the default rows=6 are all the whole array, so Je is the same 6
    x nv matrix in both versions (element for element).
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.equality_jacobian
  from: Je = m.current_jacobian(m.task_frame, 6)
  to: Je = m.current_jacobian(m.task_frame, )
  why: pin.getFrameJacobian returns the full 6 x nv frame Jacobian, and current_jacobian returns np.array(J[:rows]);
    for a 6-row array J[:6], J[:7], J[:None] and the default rows=6 are all the whole array, so Je is the same 6
    x nv matrix in both versions (element for element).
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.equality_jacobian
  from: Je = m.current_jacobian(m.task_frame, 6)
  to: Je = m.current_jacobian(m.task_frame, 7)
  why: pin.getFrameJacobian returns the full 6 x nv frame Jacobian, and current_jacobian returns np.array(J[:rows]);
    for a 6-row array J[:6], J[:7], J[:None] and the default rows=6 are all the whole array, so Je is the same 6
    x nv matrix in both versions (element for element).
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.equality_jacobian
  from: Jc = m.current_jacobian(m.support_frame, 6)
  to: Jc = m.current_jacobian(m.support_frame, None)
  why: pin.getFrameJacobian returns the full 6 x nv frame Jacobian, and current_jacobian returns np.array(J[:rows]);
    for a 6-row array J[:6], J[:7], J[:None] and the default rows=6 are all the whole array, so Jc (later cut to
    Jc[:n_c]) is the same 6 x nv matrix in both versions (element for element).
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.equality_jacobian
  from: Jc = m.current_jacobian(m.support_frame, 6)
  to: Jc = m.current_jacobian(m.support_frame, )
  why: pin.getFrameJacobian returns the full 6 x nv frame Jacobian, and current_jacobian returns np.array(J[:rows]);
    for a 6-row array J[:6], J[:7], J[:None] and the default rows=6 are all the whole array, so Jc (later cut to
    Jc[:n_c]) is the same 6 x nv matrix in both versions (element for element).
- module: wrenchplan/solve/config_problem.py
  function: ConfigProblem.equality_jacobian
  from: Jc = m.current_jacobian(m.support_frame, 6)
  to: Jc = m.current_jacobian(m.support_frame, 7)
  why: pin.getFrameJacobian returns the full 6 x nv frame Jacobian, and current_jacobian returns np.array(J[:rows]);
    for a 6-row array J[:6], J[:7], J[:None] and the default rows=6 are all the whole array, so Jc (later cut to
    Jc[:n_c]) is the same 6 x nv matrix in both versions (element for element).
- module: wrenchplan/contacts/base.py
  function: tangent_basis
  from: helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
  to: helper = np.array([2.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
  why: 'The helper only enters t1 = cross(n, helper) / |cross(n, helper)|. Scaling the helper by 2 (a power of two)
    scales every product, difference and square in the cross product and in the norm exactly (IEEE rounding commutes
    with multiplication by 2 and 4; sqrt(4x) = 2 sqrt(x) exactly), and in this branch |cross| >= sqrt(1 - 0.81)
    so no underflow/subnormals occur. The quotient is then the same correctly rounded number: t1 and t2 are bit-identical.
    Checked empirically, 200000 random normals of magnitudes 1e-3..1e3, 0 bitwise mismatches; the new tests (which
    pin t1 exactly) pass on the mutant.'
- module: wrenchplan/contacts/base.py
  function: tangent_basis
  from: helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
  to: helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 2.0, 0.0])
  why: 'Same argument as the e_x helper scaled by 2: in the else branch |n_x| >= 0.9 so |cross(n, e_y)| = sqrt(n_x^2
    + n_z^2) >= 0.9; cross(n, 2 e_y) is exactly 2 cross(n, e_y), its norm exactly twice, and the normalised t1 (hence
    t2) is bit-identical (200000 random normals, 0 mismatches).'
- module: wrenchplan/model.py
  function: _world_fixed_correction
  from: return Jl.T @ skew(w6[:3]) @ Ja + Ja.T @ skew(w6[3:]) @ Ja
  to: return Jl.T @ skew(w6[:4]) @ Ja + Ja.T @ skew(w6[3:]) @ Ja
  why: skew(v) reads only v[0], v[1], v[2]; w6[:4] and w6[:3] have the same first three entries (w6 always has 6),
    so skew(w6[:4]) is the identical matrix and the correction is bit-identical.
- module: wrenchplan/model.py
  function: RobotModel.__init__
  from: self.urdf_text = Path(spec.urdf).read_text(encoding="utf-8")
  to: self.urdf_text = Path(spec.urdf).read_text(encoding="UTF-8")
  why: 'Python''s codec lookup normalises the name (codecs.lookup(''UTF-8'') is codecs.lookup(''utf-8''), the same
    utf_8 codec): the URDF text read is identical. (encoding=None, mutant 5, is killed by test_urdf_file_is_read_as_utf8_whatever_the_locale.)'
- module: wrenchplan/model.py
  function: RobotModel._frame_parent
  from: cache = self.__dict__.setdefault("_frame_parents", {})
  to: cache = self.__dict__.setdefault(None, {})
  why: 'Only the instance-__dict__ key of the cache changes (None or another string instead of ''_frame_parents'');
    no other code reads that key, setdefault still returns one persistent dict, and its entries (a copy of the frame
    placement and the parent joint id) are the same: identical results.'
- module: wrenchplan/model.py
  function: RobotModel._frame_parent
  from: cache = self.__dict__.setdefault("_frame_parents", {})
  to: cache = self.__dict__.setdefault("XX_frame_parentsXX", {})
  why: 'Only the instance-__dict__ key of the cache changes (None or another string instead of ''_frame_parents'');
    no other code reads that key, setdefault still returns one persistent dict, and its entries (a copy of the frame
    placement and the parent joint id) are the same: identical results.'
- module: wrenchplan/model.py
  function: RobotModel._frame_parent
  from: cache = self.__dict__.setdefault("_frame_parents", {})
  to: cache = self.__dict__.setdefault("_FRAME_PARENTS", {})
  why: 'Only the instance-__dict__ key of the cache changes (None or another string instead of ''_frame_parents'');
    no other code reads that key, setdefault still returns one persistent dict, and its entries (a copy of the frame
    placement and the parent joint id) are the same: identical results.'
- module: wrenchplan/model.py
  function: RobotModel._init_limits
  from: upper = np.array(m.upperPositionLimit, dtype=float)
  to: upper = np.array(m.upperPositionLimit, )
  why: pinocchio's lowerPositionLimit/upperPositionLimit are Eigen VectorXd, exposed as float64 arrays; np.array(x)
    and np.array(x, dtype=float) both return a new, writeable float64 copy with the same values (np.array copies
    by default), which is then overridden and set read-only the same way.
- module: wrenchplan/model.py
  function: RobotModel._init_limits
  from: effort = np.array(m.effortLimit, dtype=float)[self.act_idx]
  to: effort = np.array(m.effortLimit, dtype=None)[self.act_idx]
  why: pinocchio's effortLimit is an Eigen VectorXd (float64 array); np.array with or without dtype=float gives
    the same float64 copy, so effort, tau_min and tau_max are identical.
- module: wrenchplan/model.py
  function: RobotModel._init_limits
  from: effort = np.array(m.effortLimit, dtype=float)[self.act_idx]
  to: effort = np.array(m.effortLimit, )[self.act_idx]
  why: pinocchio's effortLimit is an Eigen VectorXd (float64 array); np.array with or without dtype=float gives
    the same float64 copy, so effort, tau_min and tau_max are identical.
- module: wrenchplan/model.py
  function: RobotModel._init_limits
  from: lower = np.array(m.lowerPositionLimit, dtype=float)
  to: lower = np.array(m.lowerPositionLimit, dtype=None)
  why: pinocchio's lowerPositionLimit/upperPositionLimit are Eigen VectorXd, exposed as float64 arrays; np.array(x)
    and np.array(x, dtype=float) both return a new, writeable float64 copy with the same values (np.array copies
    by default), which is then overridden and set read-only the same way.
- module: wrenchplan/model.py
  function: RobotModel._init_limits
  from: lower = np.array(m.lowerPositionLimit, dtype=float)
  to: lower = np.array(m.lowerPositionLimit, )
  why: pinocchio's lowerPositionLimit/upperPositionLimit are Eigen VectorXd, exposed as float64 arrays; np.array(x)
    and np.array(x, dtype=float) both return a new, writeable float64 copy with the same values (np.array copies
    by default), which is then overridden and set read-only the same way.
- module: wrenchplan/model.py
  function: RobotModel._init_limits
  from: upper = np.array(m.upperPositionLimit, dtype=float)
  to: upper = np.array(m.upperPositionLimit, dtype=None)
  why: pinocchio's lowerPositionLimit/upperPositionLimit are Eigen VectorXd, exposed as float64 arrays; np.array(x)
    and np.array(x, dtype=float) both return a new, writeable float64 copy with the same values (np.array copies
    by default), which is then overridden and set read-only the same way.
- module: wrenchplan/model.py
  function: RobotModel._world_wrench_stiffness
  from: return dtau + _world_fixed_correction(self.jacobian(q, frame, 6), w6)
  to: return dtau + _world_fixed_correction(self.jacobian(q, frame, None), w6)
  why: jacobian() returns np.array(J[:rows]) of the 6-row pinocchio frame Jacobian; rows=None, the default 6 and
    7 all slice all 6 rows (J[:None] == J[:6] == J[:7]), so the correction gets the identical Jacobian.
- module: wrenchplan/model.py
  function: RobotModel._world_wrench_stiffness
  from: return dtau + _world_fixed_correction(self.jacobian(q, frame, 6), w6)
  to: return dtau + _world_fixed_correction(self.jacobian(q, frame, ), w6)
  why: jacobian() returns np.array(J[:rows]) of the 6-row pinocchio frame Jacobian; rows=None, the default 6 and
    7 all slice all 6 rows (J[:None] == J[:6] == J[:7]), so the correction gets the identical Jacobian.
- module: wrenchplan/model.py
  function: RobotModel._world_wrench_stiffness
  from: return dtau + _world_fixed_correction(self.jacobian(q, frame, 6), w6)
  to: return dtau + _world_fixed_correction(self.jacobian(q, frame, 7), w6)
  why: jacobian() returns np.array(J[:rows]) of the 6-row pinocchio frame Jacobian; rows=None, the default 6 and
    7 all slice all 6 rows (J[:None] == J[:6] == J[:7]), so the correction gets the identical Jacobian.
- module: wrenchplan/model.py
  function: RobotModel._zero_forces
  from: 'if getattr(self, "_fext", None) is None:'
  to: 'if getattr(None, "_fext", None) is None:'
  why: 'The mutant builds a fresh vector of njoints zero forces on every call instead of reusing one. For valid
    inputs the reused vector is all zeros at every entry: _world_wrench_stiffness and geometric_stiffness_total
    reset each force they set right after computeStaticTorqueDerivatives, so pinocchio receives identical forces
    and the results are identical. (Only after a call that raised mid-loop on an invalid wrench of length > 6 does
    the reused vector keep a stale force; there the mutant is the correct one; reported as a bug, not something
    a passing test could assert.)'
- module: wrenchplan/model.py
  function: RobotModel._zero_forces
  from: 'if getattr(self, "_fext", None) is None:'
  to: 'if getattr(self, "XX_fextXX", None) is None:'
  why: 'The mutant builds a fresh vector of njoints zero forces on every call instead of reusing one. For valid
    inputs the reused vector is all zeros at every entry: _world_wrench_stiffness and geometric_stiffness_total
    reset each force they set right after computeStaticTorqueDerivatives, so pinocchio receives identical forces
    and the results are identical. (Only after a call that raised mid-loop on an invalid wrench of length > 6 does
    the reused vector keep a stale force; there the mutant is the correct one; reported as a bug, not something
    a passing test could assert.)'
- module: wrenchplan/model.py
  function: RobotModel._zero_forces
  from: 'if getattr(self, "_fext", None) is None:'
  to: 'if getattr(self, "_FEXT", None) is None:'
  why: 'The mutant builds a fresh vector of njoints zero forces on every call instead of reusing one. For valid
    inputs the reused vector is all zeros at every entry: _world_wrench_stiffness and geometric_stiffness_total
    reset each force they set right after computeStaticTorqueDerivatives, so pinocchio receives identical forces
    and the results are identical. (Only after a call that raised mid-loop on an invalid wrench of length > 6 does
    the reused vector keep a stale force; there the mutant is the correct one; reported as a bug, not something
    a passing test could assert.)'
- module: wrenchplan/model.py
  function: RobotModel.current_jacobian
  from: 'def current_jacobian(self, frame: int, rows: int = 6) -> np.ndarray:'
  to: 'def current_jacobian(self, frame: int, rows: int = 7) -> np.ndarray:'
  why: The default only feeds J[:rows] of pinocchio's 6-row frame Jacobian; J[:7] and J[:6] are the same 6 rows,
    so a call without 'rows' returns the identical (6, n) matrix.
- module: wrenchplan/model.py
  function: RobotModel.embed_actuated
  from: 'if getattr(self, "_act_flat", None) is None:  # flat indices of the (act, act) block'
  to: 'if getattr(None, "_act_flat", None) is None:  # flat indices of the (act, act) block'
  why: 'Cache of the flat indices of the (act, act) block: the mutant recomputes act_idx[:, None] * nv + act_idx[None,
    :] on every call from the same act_idx and nv (never changed after __init__), giving the identical index array;
    the returned matrix is a new array in both versions, so results are identical (only the recomputation cost differs).'
- module: wrenchplan/model.py
  function: RobotModel.embed_actuated
  from: K_a = np.asarray(K_a, dtype=float)
  to: K_a = np.asarray(K_a, dtype=None)
  why: 'K_a is used only for its shape (the same for any dtype) and as the right-hand side of out.flat[...] = K_a.ravel()
    into the float64 ''out'': that assignment casts each entry to float64 exactly as np.asarray(K_a, dtype=float)
    does (ints/bools/float16/32/64 convert exactly or with the same round-to-nearest), with no arithmetic before
    the cast, so ''out'' is bit-identical for every real-valued K_a. The new test passes an integer list to pin
    this.'
- module: wrenchplan/model.py
  function: RobotModel.embed_actuated
  from: K_a = np.asarray(K_a, dtype=float)
  to: K_a = np.asarray(K_a, )
  why: 'K_a is used only for its shape (the same for any dtype) and as the right-hand side of out.flat[...] = K_a.ravel()
    into the float64 ''out'': that assignment casts each entry to float64 exactly as np.asarray(K_a, dtype=float)
    does (ints/bools/float16/32/64 convert exactly or with the same round-to-nearest), with no arithmetic before
    the cast, so ''out'' is bit-identical for every real-valued K_a. The new test passes an integer list to pin
    this.'
- module: wrenchplan/model.py
  function: RobotModel.embed_actuated
  from: 'if getattr(self, "_act_flat", None) is None:  # flat indices of the (act, act) block'
  to: 'if getattr(self, "XX_act_flatXX", None) is None:  # flat indices of the (act, act) block'
  why: 'Cache of the flat indices of the (act, act) block: the mutant recomputes act_idx[:, None] * nv + act_idx[None,
    :] on every call from the same act_idx and nv (never changed after __init__), giving the identical index array;
    the returned matrix is a new array in both versions, so results are identical (only the recomputation cost differs).'
- module: wrenchplan/model.py
  function: RobotModel.embed_actuated
  from: 'if getattr(self, "_act_flat", None) is None:  # flat indices of the (act, act) block'
  to: 'if getattr(self, "_ACT_FLAT", None) is None:  # flat indices of the (act, act) block'
  why: 'Cache of the flat indices of the (act, act) block: the mutant recomputes act_idx[:, None] * nv + act_idx[None,
    :] on every call from the same act_idx and nv (never changed after __init__), giving the identical index array;
    the returned matrix is a new array in both versions, so results are identical (only the recomputation cost differs).'
- module: wrenchplan/model.py
  function: RobotModel.geometric_stiffness
  from: 'if w is None or not np.any(w):'
  to: 'if w is None and not np.any(w):'
  why: 'w None: both versions return zeros (np.any(None) is False, so the mutant''s condition is True). w given
    but all zero: the mutant computes the part with w6 = 0: computeStaticTorqueDerivatives with zero external forces
    minus computeGeneralizedGravityDerivatives is exactly 0 (the same pinocchio arithmetic with zero force terms;
    checked bitwise on 200 random q of the test robot, and the existing dual-Panda test asserts exact zeros and
    passes on the mutant), and J^T [0]x J terms are exact zeros; the result equals the zero matrix of the original
    (at most the sign of a zero differs).'
- module: wrenchplan/model.py
  function: RobotModel.geometric_stiffness_total
  from: 'if w is None or not np.asarray(w).any():'
  to: 'if w is None and not np.asarray(w).any():'
  why: A None wrench is skipped by both versions. A zero wrench is applied by the mutant as a zero spatial force
    (fext[j] + 0 leaves the force unchanged) and a zero correction (J^T [0]x J = 0), and the finally clause resets
    it; when both wrenches are zero the mutant returns computeStaticTorqueDerivatives with zero forces, bit-identical
    to computeGeneralizedGravityDerivatives (checked bitwise on 200 random q). Same values in every case.
- module: wrenchplan/model.py
  function: RobotModel.jacobian
  from: 'def jacobian(self, q: np.ndarray, frame: int, rows: int = 6) -> np.ndarray:'
  to: 'def jacobian(self, q: np.ndarray, frame: int, rows: int = 7) -> np.ndarray:'
  why: The default only feeds J[:rows] of pinocchio's 6-row frame Jacobian; J[:7] and J[:6] are the same 6 rows,
    so a call without 'rows' returns the identical (6, n) matrix.
- module: wrenchplan/model.py
  function: RobotModel.static_torque
  from: w = np.asarray(w, dtype=float)
  to: w = np.asarray(w, dtype=None)
  why: w only enters len(w) (dtype-independent) and the product J[:len(w)].T @ w with the float64 Jacobian; NumPy
    promotes an int/bool/float16/float32 w to float64 before the float64 matmul, exactly what np.asarray(w, dtype=float)
    does first, so tau is bit-identical (checked bitwise for 300 integer wrenches). Only exotic inputs outside the
    documented ndarray of reals (np.longdouble, Decimal objects) would differ; every caller passes float arrays.
- module: wrenchplan/model.py
  function: RobotModel.static_torque
  from: w = np.asarray(w, dtype=float)
  to: w = np.asarray(w, )
  why: w only enters len(w) (dtype-independent) and the product J[:len(w)].T @ w with the float64 Jacobian; NumPy
    promotes an int/bool/float16/float32 w to float64 before the float64 matmul, exactly what np.asarray(w, dtype=float)
    does first, so tau is bit-identical (checked bitwise for 300 integer wrenches). Only exotic inputs outside the
    documented ndarray of reals (np.longdouble, Decimal objects) would differ; every caller passes float arrays.
- module: wrenchplan/statics/polytope.py
  function: chebyshev_center
  from: c[-1] = -1.0
  to: c[-1] = -2.0
  why: 'The LP is min c.(x, r) over the same feasible set; scaling the objective by the positive factor 2 leaves
    the set of minimisers unchanged, and the function returns res.x (the minimiser: centre and radius r = res.x[-1]),
    never res.fun, so the returned centre and radius are the same. HiGHS scales the cost vector itself; on 400 random
    2..6-D systems (random and lattice normals, ties such as the non-unique centre of a 4 x 2 box) the two objectives
    gave bit-identical res.x and status.'
- module: wrenchplan/statics/polytope.py
  function: chebyshev_center
  from: method="highs", / )
  to: )
  why: scipy.optimize.linprog's default is method="highs" (signature linprog(..., method='highs', ...) in the installed
    scipy 1.17), so leaving the argument out calls the identical solver with identical options.
- module: wrenchplan/statics/polytope.py
  function: chebyshev_center
  from: method="highs",
  to: method="HIGHS",
  why: linprog lower-cases the method name first (meth = method.lower() in scipy/optimize/_linprog.py) before dispatching,
    so "HIGHS" selects exactly the same HiGHS solver as "highs".
- module: wrenchplan/statics/polytope.py
  function: convex_hull
  from: V = np.asarray(V, dtype=float)
  to: V = np.asarray(V, dtype=None)
  why: 'V is used only for V.ndim / V.shape (the same for any dtype) and passed to scipy ConvexHull, which converts
    its points to a C-contiguous float64 array itself (hull.points is float64 for int or float32 input), so qhull
    receives the same numbers: equations, simplices, vertices and volume are identical (checked for an int input:
    array_equal on equations and simplices, equal volume).'
- module: wrenchplan/statics/polytope.py
  function: convex_hull
  from: V = np.asarray(V, dtype=float)
  to: V = np.asarray(V, )
  why: 'Same as dtype=None: without dtype np.asarray keeps the input dtype, only ndim/shape are read from V here,
    and ConvexHull converts the points to float64 itself, so qhull sees the same values and the returned hull is
    the same.'
- module: wrenchplan/statics/polytope.py
  function: polytope_from_halfspaces
  from: keep = scale > 1e-12 * max(scale.max(initial=0.0), 1.0)
  to: keep = scale > 1e-12 * max(scale.max(initial=1.0), 1.0)
  why: 'scale holds row norms (>= 0, finite: non-finite data was refused just before). The outer max(., 1.0) already
    includes 1.0, so max(max(S u {0}), 1) = max(max(S), 1) = max(max(S u {1}), 1) for every S (also for S empty:
    both give 1.0). The threshold, hence keep, is identical.'
- module: wrenchplan/solve/restoration.py
  function: _bound_only
  from: ineq = float(np.max(problem.inequalities(z), initial=-np.inf))
  to: ineq = float(np.max(problem.inequalities(z), initial=None))
  why: 'The initial value of a max reduction only matters for an empty array: for ufunc reductions initial=None
    means "no initial value" (the first element starts the reduction), so on a non-empty array both give the same
    maximum bit for bit. ConfigProblem.inequalities is never empty: it always holds the 2 n_a torque-limit rows
    plus the contact-set rows of W_c, and every contact kind has at least one (bilateral 2*rows, friction 1 cone
    row, unilateral 5 rows) and every task has a contact. The new tests pin ineq to problem.inequalities(z).max()
    and pass on the mutant.'
- module: wrenchplan/solve/restoration.py
  function: _bound_only
  from: ineq = float(np.max(problem.inequalities(z), initial=-np.inf))
  to: ineq = float(np.max(problem.inequalities(z), ))
  why: 'Same argument as initial=None: without initial, np.max of a non-empty array is the same maximum; ConfigProblem.inequalities
    always has the torque-limit and contact-set rows, so the array is never empty and -inf is never reached.'
- module: wrenchplan/solve/restoration.py
  function: _stuck
  from: problem = ConfigProblem(model, task, terms)
  to: problem = ConfigProblem(model, task, )
  why: In _stuck the problem is only used for problem.evaluate(problem.pack(q, f_c)) and as the argument of the
    fit tests. ConfigProblem stores terms only in self.terms, which is read by ConfigProblem.cost alone (never called
    here); pack and _evaluate do not depend on terms (the cached Evaluation is the same). The only fit test of the
    project, CapacityPenalty.fits/inequalities, reads problem.model, task, f_e, box, tau_lim and force_scale, none
    of which depends on terms. So every fit test returns the same answer.
- module: wrenchplan/solve/restoration.py
  function: optimize_with_restoration
  from: from_best, stuck = False, False
  to: from_best, stuck = False, True
  why: The initial value of stuck is never read. stuck is read only in the elif of rounds rnd >= 1; round 0 takes
    the rnd == 0 branch, and every round that does not leave the loop by the `break` on a fitting plan ends with
    stuck = _stuck(...), so by the time round 1 reads stuck it always holds round 0's _stuck answer. (The other
    initial value, from_best = True, is read in round 1 and is killed by the new tests.)
- module: wrenchplan/mast/decomposition.py
  function: null_basis
  from: 'if abs(np.linalg.det(J_s)) < 1e-9:'
  to: 'if abs(np.linalg.det(J_s)) <= 1e-9:'
  why: 'np.linalg.det returns sign*exp(sum log|u_ii|), and no float rounds through exp to exactly 1e-9: around log(1e-9)
    the results jump from 9.999999999999972e-10 to 1.0000000000000007e-9 (numpy 2.4.6), so no stage Jacobian has
    a determinant of exactly 1e-9 and "< 1e-9" and "<= 1e-9" decide alike for every input (tests/test_small_core_exact.py
    pins the two neighbours on either side).'
- module: wrenchplan/statics/stiffness.py
  function: compute_stiffness_maps
  from: n = Kbar.shape[0]
  to: n = Kbar.shape[1]
  why: 'n is only used for eye = np.eye(n) (the right-hand side of the Kbar solve and N_c). For a square Kbar, the
    documented (n, n) input and the only one callers build (effective_stiffness of (n, n) matrices), shape[0] ==
    shape[1], so the two lines are identical. For a non-square 2-D Kbar both versions fail in the same place with
    the same message: np.linalg.cond does not depend on eye (same ''Kbar is singular (condition number c)'' if c
    > 1e13), and otherwise np.linalg.solve rejects the non-square A before looking at B (''Last 2 dimensions of
    the array must be square'', a LinAlgError), which _solve turns into ''Kbar is singular'' either way; checked
    on 3x4, 4x3, 3x5 and 2x3 inputs with check on and off, with and without J_c, identical exception types and messages.'
- module: wrenchplan/statics/stiffness.py
  function: compute_stiffness_maps
  from: n_e = Lam.shape[0]
  to: n_e = Lam.shape[1]
  why: 'Lam = (J_e @ KN) @ J_e.T has shape (n_e, n) @ (n, n_e) = (n_e, n_e): it is square by construction for every
    2-D J_e, so Lam.shape[0] == Lam.shape[1] always (for a 1-D J_e Lam is a 0-d scalar and both lines raise the
    same IndexError).'
- module: wrenchplan/statics/wrench_space.py
  function: clip_box
  from: extent = np.abs(desired_vertices - nominal).max(axis=0)
  to: extent = np.abs(desired_vertices - nominal).max(axis=None)
  why: extent is only used through extent.max() on the next line. max(axis=0) then .max() is the maximum over all
    entries, and so is max(axis=None) (a scalar, whose .max() is itself), for an array of any shape with at least
    one axis. Both give the same half-width, so lo and hi are identical.
- module: wrenchplan/statics/wrench_space.py
  function: clip_box
  from: extent = np.abs(desired_vertices - nominal).max(axis=0)
  to: extent = np.abs(desired_vertices - nominal).max(axis=1)
  why: 'extent is only used through extent.max(). For the (N, d) vertex arrays clip_box gets (the desired W_e^d
    vertices; wrench_polytopes passes them on to polytope_from_vertices, which needs (N, d)), the row maxima (axis=1)
    and the column maxima (axis=0) have the same overall maximum: it is the largest |V - f_e*| entry either way,
    so lo and hi are identical. It could only differ for a 1-D input, where axis=1 raises and axis=0 gives a scalar,
    but a 1-D array is not a valid vertex set (wrench_polytopes would fail on it in polytope_from_vertices anyway).'
