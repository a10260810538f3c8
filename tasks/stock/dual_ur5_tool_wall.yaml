# Stock benchmark (issue 21): tasks/stock/dual_ur5_wall.yaml on robots/stock/dual_ur5_tool.yaml (tool points
# 40 mm beyond the flanges, as the unreachable answer says).
name: dual_ur5_tool_wall
robot: ../../robots/stock/dual_ur5_tool.yaml
task:
  position: [0.80, 0.0, 1.15]
  space: force
  surface: {normal: [1, 0, 0]}           # the task wall (plane through task.position)
wrench_set:
  type: simplex
  nominal: [5.0, 0.0, 0.0]               # N, pushing into the wall (+x)
  deltas:
  - [0.0, 0.0, 0.0]
  - [25, -5, -5]
  - [25, 5, -5]
  - [25, -5, 5]
  - [25, 5, 5]
support:
  surface: plane
  point: [-0.75, 0.0, 1.15]
  normal: [-1.0, 0.0, 0.0]               # from the robot into the support wall
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-0.75, 0.0, 1.15]
contact: {type: friction, rows: 3, mu: 0.5, pyramid_facets: 8}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
