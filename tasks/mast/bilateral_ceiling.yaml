# Thesis Sec. 3.6.2 / Figs. 3.11-3.12 on the mast telerobot: the right tool exerts a box of forces on
# a vertical wall at x = 1.75 m while the left hand holds (bilateral grip, |f_c|_inf <= 250 N) a
# horizontal surface above the robot at z = 11.3 m. Wrenches applied BY the robot ON the environment
# (world frame). Task forces: x 60..180 N, y and z +/-30 N (|f_e| up to 185 N).
name: mast_bilateral_ceiling
description: 'Mast telerobot: bilateral hold on a horizontal surface above (thesis Fig. 3.11)'
robot: ../../robots/mast_iiwa.yaml
task:
  position: [1.75, 0.0, 10.6]
  orientation: {rpy: [0, 1.5708, 0]}
  space: force
  surface: {normal: [1, 0, 0]}   # the task wall (plane through task.position)
wrench_set:
  type: box
  nominal: [120.0, 0.0, 0.0]
  half_widths: [60.0, 30.0, 30.0]
support:
  surface: plane
  point: [0.3, 0.0, 11.3]
  normal: [0.0, 0.0, 1.0]
  u_axis: [1.0, 0.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.5, 0.5]
  contact_point: [0.3, 0.0, 11.3]
  body: panel                  # a 1 m x 1 m panel, 5 cm thick (not a half-space: the mast stands behind it)
  thickness: 0.05
contact: {type: bilateral, rows: 3, alpha: 250.0}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
