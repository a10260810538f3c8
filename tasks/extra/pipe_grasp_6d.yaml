# Pipe grasping (thesis Figs. 3.13-3.16): the support hand grips a horizontal pipe (a bar,
# bilateral 6-row grip: force box alpha, moment box alpha_moment) while the tool exerts a
# full 6-D wrench set on the task wall. Wrenches are applied BY the robot ON the
# environment, world frame, [force; moment] in N and N m.
name: pipe_grasp_6d
description: Pipe grasp with a 6-row grip and a 6-D task wrench box
robot: ../../robots/dual_panda.yaml
task:
  position: [0.85, 0.0, 1.55]
  space: wrench
  surface: {normal: [1, 0, 0]}   # the task wall (plane through task.position), kept clear of all but the tool
wrench_set:
  type: box
  nominal: [15.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  half_widths: [10.0, 10.0, 10.0, 0.5, 0.5, 0.5]
support:
  surface: bar
  point: [-0.6, -0.3, 1.45]
  end: [-0.6, 0.3, 1.45]
contact:
  type: bilateral
  rows: 6
  alpha: 70.0
  alpha_moment: 8.0
margins: {torque: 0.5, contact: 2.0, wrench_ball: 0.5}
solver: {seed: 0}
