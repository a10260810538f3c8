# Stock benchmark (issue 21): tasks/stock/dual_ur10_wall.yaml on robots/stock/dual_ur10_tool.yaml (tool points
# 45 mm beyond the flanges, as the unreachable answer says).
name: dual_ur10_tool_wall
robot: ../../robots/stock/dual_ur10_tool.yaml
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
