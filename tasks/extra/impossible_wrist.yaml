# An impossible task (issue 11): a 6-D wrench task with the tool orientation prescribed
# (tool z axis along +x, towards the task wall) whose nominal moment about the tool axis,
# 14 N m, exceeds the Panda's 12 N m wrist limit (right_panda_joint7). With the tool pose
# prescribed that joint's body is fixed, so its torque is the same in every configuration
# and for every K_a: `wrenchplan solve` answers infeasible at once, naming the joint
# (wrenchplan.bounds). Otherwise the pipe grasp of pipe_grasp_6d.yaml. Wrenches are applied
# BY the robot ON the environment, world frame, [force; moment] in N and N m.
name: impossible_wrist
description: 6-D wrench task whose nominal moment about the tool axis overloads the wrist
robot: ../../robots/dual_panda.yaml
task:
  position: [0.7, 0.0, 1.55]
  orientation: {rpy: [0.0, 1.5707963267948966, 0.0]}
  space: wrench
wrench_set:
  type: box
  nominal: [15.0, 0.0, 0.0, 14.0, 0.0, 0.0]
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
