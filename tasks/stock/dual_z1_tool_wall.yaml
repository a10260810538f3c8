# Stock benchmark (issue 21): tasks/stock/dual_z1_wall.yaml on robots/stock/dual_z1_tool.yaml (tool points
# 40 mm beyond the flanges, as the unreachable answer says).
name: dual_z1_tool_wall
robot: ../../robots/stock/dual_z1_tool.yaml
task:
  position: [0.70, 0.0, 1.25]
  space: force
  surface: {normal: [1, 0, 0]}
wrench_set:
  type: simplex
  nominal: [3.0, 0.0, 0.0]
  deltas:
  - [0.0, 0.0, 0.0]
  - [12, -3, -3]
  - [12, 3, -3]
  - [12, -3, 3]
  - [12, 3, 3]
support:
  surface: plane
  point: [-0.65, 0.0, 1.20]
  normal: [-1.0, 0.0, 0.0]
  u_axis: [0.0, 1.0, 0.0]
  u_bounds: [-0.5, 0.5]
  v_bounds: [-0.4, 0.4]
  contact_point: [-0.65, 0.0, 1.20]
contact: {type: friction, rows: 3, mu: 0.5, pyramid_facets: 8}
margins: {torque: 0.5, contact: 2.0, wrench_ball: 1.0}
solver: {seed: 0}
