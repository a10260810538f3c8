# Baxter on an elastic 2-DoF base (robots/baxter_elastic.yaml: stock URDF, base, locked head and
# fingers all declared in YAML). The left gripper props on a table in front-left of the robot
# (frictional point contact, mu = 0.5); the right gripper pushes on a wall in front with a
# drilling-like force simplex. Wrenches are applied BY the robot ON the environment (world frame).
name: baxter_wall
description: Baxter on an elastic base pushes on a wall while the left hand props on a table
robot: ../../robots/baxter_elastic.yaml
task:
  position: [0.95, -0.35, 1.15]       # on the wall x = 0.95 m
  space: force
  surface: {normal: [1, 0, 0]}         # the wall, kept clear of all but the tool
wrench_set:
  type: simplex
  nominal: [8.0, 0.0, 0.0]            # N, pushing into the wall (+x)
  deltas:
  - [0.0, 0.0, 0.0]
  - [12.0, -3.0, -4.0]
  - [12.0, 3.0, -4.0]
  - [12.0, -3.0, 4.0]
  - [12.0, 3.0, 4.0]
support:
  surface: plane                       # a table top at z = 0.80 m
  point: [0.75, 0.45, 0.80]
  normal: [0.0, 0.0, -1.0]             # from the hand into the table: down
  u_axis: [1.0, 0.0, 0.0]
  u_bounds: [-0.25, 0.25]
  v_bounds: [-0.25, 0.25]
  contact_point: [0.75, 0.45, 0.80]
  body: panel                          # a 4 cm table top over the u/v bounds (not the half-space below it)
  thickness: 0.04
contact: {type: friction, rows: 3, mu: 0.5, pyramid_facets: 8}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
