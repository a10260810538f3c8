# Stock benchmark (issue 21): a UR5 (support) and a Panda (tool) on an elastic base
# (robots/stock/ur5_panda.yaml, bare flanges, per-mount SRDFs). The Panda's flange pushes on a wall at
# x = 0.80 m, up to 30 N into it and +/-5 N sideways (the Panda: 3 kg payload, 12 N m wrist joints),
# while the UR5's flange props on a wall at x = -0.75 m (frictional point contact, mu = 0.5).
# Wrenches are applied BY the robot ON the environment.
# Expected answer: unreachable (tool-frame cause); ur5_panda_tool_wall.yaml is the corrected variant.
name: ur5_panda_wall
robot: ../../robots/stock/ur5_panda.yaml
task:
  position: [0.80, 0.0, 1.15]
  space: force
  surface: {normal: [1, 0, 0]}
wrench_set:
  type: simplex
  nominal: [5.0, 0.0, 0.0]
  deltas:
  - [0.0, 0.0, 0.0]
  - [25, -5, -5]
  - [25, 5, -5]
  - [25, -5, 5]
  - [25, 5, 5]
support:
  surface: plane
  point: [-0.75, 0.0, 1.15]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-0.75, 0.0, 1.15]
contact: {type: friction, rows: 3, mu: 0.5, pyramid_facets: 8}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
