# wrenchplan robot spec: ur10_xarm7.yaml with the contact points moved out of the hands, as the unreachable
# answer of tasks/stock/ur10_xarm7_wall.yaml says:
#   support frame: "move the frame left_tool0 out along its z by >= 45 mm"
#   task frame: right_link_eef >= 49 mm, rounded up to 50 mm
# Tool points 45 mm (support) and 50 mm (tool) beyond the flanges. Otherwise as ur10_xarm7.yaml.
name: ur10_xarm7_tool
base:
  root: world
  origin: {xyz: [0, 0, 0.20]}
  segments:
    - name: column
      joint: {name: base_u, type: universal, stiffness: [8000.0, 8000.0], damping: [150.0, 150.0], limits: [-0.2, 0.2]}
      length: 0.70
      mass: 30.0
      com: [0, 0, 0.35]
      inertia: [1.3, 1.3, 0.1, 0, 0, 0]
    - name: torso
      joint: {name: base_j, type: revolute, axis: y, stiffness: 6000.0, damping: 100.0, limits: [-0.2, 0.2]}
      length: 0.12
      mass: 30.0
      com: [0, 0, 0.06]
      inertia: [0.6, 0.6, 0.9, 0, 0, 0]
  mounts:                                # arm bases 1.14 m above the floor
    - urdf: example-robot-data:ur_description/urdf/ur10_robot.urdf
      prefix: left_
      parent: torso
      pose: {xyz: [-0.30, 0, 0.12], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
    - urdf: example-robot-data:xarm_description/urdf/xarm7.urdf
      prefix: right_
      parent: torso
      pose: {xyz: [0.25, 0, 0.12]}
frames:                                  # tool points on the flange axes
  - {name: left_tool, parent: left_tool0, xyz: [0, 0, 0.045]}
  - {name: right_tool, parent: right_link_eef, xyz: [0, 0, 0.050]}
support_frame: left_tool
task_frame: right_tool
