# Thesis Table 3.3, scenario II (frictional contact, mu = 0.3). Converted to the wrenchplan convention:
# wrenches are applied BY the robot ON the environment (world frame). The thesis's f_e is the
# force ON the robot, so every f_e* and df_e^i below is the thesis value with its sign flipped.
# Support wall at x = -0.7 m (inward normal -x); task wall at x = 0.85 m.
name: friction_II_wall_map
description: 'Thesis Table 3.3 scenario II (frictional contact, mu = 0.3), the base task of the wall map example (wrenchplan map)'
robot: ../../robots/dual_panda.yaml
task:
  position: [0.85, -0.05, 1.55]
  space: force
  surface: {normal: [1, 0, 0]}   # the task wall (plane through task.position), kept clear of all but the tool
wrench_set:
  type: simplex
  nominal: [10, 0.0, 0.0]
  deltas:
  - [0.0, 0.0, 0.0]
  - [30, -7.5, -13]
  - [30, 7.5, -13]
  - [30, -7.5, 13]
  - [30, 7.5, 13]
  - [30, -15, 0.0]
  - [30, 15, 0.0]
support:
  surface: plane
  point: [-0.7, 0.0, 1.5]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-0.7, 0.0, 1.5]
contact: {type: friction, rows: 3, mu: 0.3, pyramid_facets: 8}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
