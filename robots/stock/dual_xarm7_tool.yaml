# wrenchplan robot spec: dual_xarm7.yaml with the contact points moved out of the hands, as the unreachable
# answer of tasks/stock/dual_xarm7_wall.yaml says:
#   task frame: "move the frame right_link_eef out along its z by >= 50 mm"
#   support frame: left_link_eef >= 48 mm (`wrenchplan robot` says >= 46 mm for both: too little, see BENCHMARKS.md)
#   the larger, 50 mm, for both arms
# Tool points 50 mm beyond the flanges. Otherwise as dual_xarm7.yaml.
name: dual_xarm7_tool
base:
  root: world
  origin: {xyz: [0, 0, 0.30]}
  segments:
    - name: mast                         # a column on a compliant mount (universal joint: x then y)
      joint: {name: base_u, type: universal, stiffness: [2500.0, 2500.0], damping: [50.0, 50.0], limits: [-0.2, 0.2]}
      length: 0.70
      mass: 12.0
      com: [0, 0, 0.35]
      inertia: [0.5, 0.5, 0.03, 0, 0, 0]
    - name: torso                        # the shoulder plate, rolling on the column
      joint: {name: base_j, type: revolute, axis: x, stiffness: 2000.0, damping: 30.0, limits: [-0.2, 0.2]}
      length: 0.10
      mass: 10.0
      com: [0, 0, 0.05]
      inertia: [0.2, 0.2, 0.3, 0, 0, 0]
  mounts:                                # arm bases 1.20 m above the floor, 0.4 m apart
    - urdf: example-robot-data:xarm_description/urdf/xarm7.urdf
      prefix: left_
      parent: torso
      pose: {xyz: [-0.20, 0, 0.10], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
    - urdf: example-robot-data:xarm_description/urdf/xarm7.urdf
      prefix: right_
      parent: torso
      pose: {xyz: [0.20, 0, 0.10]}
frames:                                  # tool points on the flange axes
  - {name: left_tool, parent: left_link_eef, xyz: [0, 0, 0.050]}
  - {name: right_tool, parent: right_link_eef, xyz: [0, 0, 0.050]}
support_frame: left_tool
task_frame: right_tool
