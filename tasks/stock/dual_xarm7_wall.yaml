# Stock benchmark (issue 21): two xArm7s on an elastic base (robots/stock/dual_xarm7.yaml, bare flanges).
# The right flange pushes on a wall at x = 0.70 m, up to 20 N into it and +/-4 N sideways (sized for the
# xArm7: 3.5 kg payload, 20 N m wrists), while the left flange holds a wall at x = -0.65 m (bilateral
# hold, alpha = 60 N). Wrenches are applied BY the robot ON the environment.
# Expected answer: unreachable (tool-frame cause); dual_xarm7_tool_wall.yaml is the corrected variant.
name: dual_xarm7_wall
robot: ../../robots/stock/dual_xarm7.yaml
task:
  position: [0.70, 0.0, 1.25]
  space: force
  surface: {normal: [1, 0, 0]}
wrench_set:
  type: simplex
  nominal: [4.0, 0.0, 0.0]
  deltas:
  - [0.0, 0.0, 0.0]
  - [16, -4, -4]
  - [16, 4, -4]
  - [16, -4, 4]
  - [16, 4, 4]
support:
  surface: plane
  point: [-0.65, 0.0, 1.20]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-0.65, 0.0, 1.20]
contact: {type: bilateral, rows: 3, alpha: 60.0}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
