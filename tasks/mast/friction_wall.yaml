# Thesis Sec. 3.6.2 / Figs. 3.9-3.10 on the mast telerobot: the right tool pushes a vertical wall at
# x = 1.75 m (about 10.7 m up) while the left tool props itself by friction (mu = 0.3) on the
# opposite vertical wall at x = -0.2 m. Wrenches applied BY the robot ON the environment (world
# frame). Task forces up to |f_e| = 206 N (x component 100..200 N, +/-25 N tangential).
name: mast_friction_wall
description: 'Mast telerobot: frictional support on the opposite vertical wall (thesis Fig. 3.9)'
robot: ../../robots/mast_iiwa.yaml
task:
  position: [1.75, 0.0, 10.7]
  orientation: {rpy: [0, 1.5708, 0]}
  space: force
  surface: {normal: [1, 0, 0]}   # the task wall (plane through task.position)
wrench_set:
  type: simplex
  nominal: [100.0, 0.0, 0.0]
  deltas:
  - [0.0, 0.0, 0.0]
  - [100.0, -25.0, -25.0]
  - [100.0, 25.0, -25.0]
  - [100.0, -25.0, 25.0]
  - [100.0, 25.0, 25.0]
support:
  surface: plane
  point: [-0.2, 0.0, 10.6]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.5, 0.5]
  contact_point: [-0.2, 0.0, 10.6]
  body: panel                  # a 1 m x 1 m panel, 5 cm thick (not a half-space: the mast stands behind it)
  thickness: 0.05
contact: {type: friction, rows: 3, mu: 0.3, pyramid_facets: 8}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
