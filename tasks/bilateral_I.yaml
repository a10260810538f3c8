# Thesis Table 3.2, scenario I (bilateral holding, alpha = 70 N). Converted to the wrenchplan convention:
# wrenches are applied BY the robot ON the environment (world frame). The thesis's f_e is the
# force ON the robot, so every f_e* and df_e^i below is the thesis value with its sign flipped.
# Support wall at x = -0.7 m (inward normal -x); task wall at x = 0.8 m.
name: bilateral_I
description: 'Thesis Table 3.2 scenario I: bilateral holding, alpha = 70 N'
robot: ../robots/dual_panda.yaml
task:
  position: [0.8, 0.0, 1.6]
  space: force
  surface: {normal: [1, 0, 0]}   # the task wall (plane through task.position), kept clear of all but the tool
wrench_set:
  type: simplex
  nominal: [0.0, 0.0, 0.0]
  deltas:
  - [-35, -35, -28]
  - [-35, -35, 28]
  - [-35, 35, -28]
  - [-35, 35, 28]
  - [35, -35, -28]
  - [35, -35, 28]
  - [35, 35, -28]
  - [35, 35, 28]
support:
  surface: plane
  point: [-0.7, 0.0, 1.5]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-0.7, 0.0, 1.5]
contact: {type: bilateral, rows: 3, alpha: 70.0}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
