# Stock benchmark (issue 21): two UR10s on an elastic base (robots/stock/dual_ur10.yaml, bare flanges).
# The right flange pushes on a wall at x = 1.10 m, up to 100 N into it and +/-20 N sideways (sized for
# the UR10: 10 kg payload, 54 N m wrists), while the left flange holds a wall at x = -1.05 m
# (bilateral hold, alpha = 150 N). Wrenches are applied BY the robot ON the environment.
# Expected answer: unreachable (tool-frame cause); dual_ur10_tool_wall.yaml is the corrected variant.
name: dual_ur10_wall
robot: ../../robots/stock/dual_ur10.yaml
task:
  position: [1.10, 0.0, 1.20]
  space: force
  surface: {normal: [1, 0, 0]}
wrench_set:
  type: simplex
  nominal: [20.0, 0.0, 0.0]
  deltas:
  - [0.0, 0.0, 0.0]
  - [80, -20, -20]
  - [80, 20, -20]
  - [80, -20, 20]
  - [80, 20, 20]
support:
  surface: plane
  point: [-1.05, 0.0, 1.20]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-1.05, 0.0, 1.20]
contact: {type: bilateral, rows: 3, alpha: 150.0}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
