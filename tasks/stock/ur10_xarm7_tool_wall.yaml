# Stock benchmark (issue 21): tasks/stock/ur10_xarm7_wall.yaml on robots/stock/ur10_xarm7_tool.yaml (tool points
# 45 mm (support) and 50 mm (tool) beyond the flanges, as the unreachable answer says).
name: ur10_xarm7_tool_wall
robot: ../../robots/stock/ur10_xarm7_tool.yaml
task:
  position: [0.75, 0.0, 1.25]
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
  point: [-1.00, 0.0, 1.20]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-1.00, 0.0, 1.20]
contact: {type: bilateral, rows: 3, alpha: 60.0}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
