# wrenchplan robot spec: dual_ur10.yaml with the contact points moved out of the hands, as the unreachable
# answer of tasks/stock/dual_ur10_wall.yaml says:
#   task frame: "move the frame right_tool0 out along its z by >= 45 mm"
#   support frame: left_tool0 >= 44 mm
#   the larger, 45 mm, for both arms
# Tool points 45 mm beyond the flanges. Otherwise as dual_ur10.yaml.
name: dual_ur10_tool
base:
  root: world
  origin: {xyz: [0, 0, 0.20]}
  segments:
    - name: column                       # a stiffer column on a compliant mount (universal joint: x then y)
      joint: {name: base_u, type: universal, stiffness: [8000.0, 8000.0], damping: [150.0, 150.0], limits: [-0.2, 0.2]}
      length: 0.70
      mass: 30.0
      com: [0, 0, 0.35]
      inertia: [1.3, 1.3, 0.1, 0, 0, 0]
    - name: torso                        # the shoulder plate, pitching on the column
      joint: {name: base_j, type: revolute, axis: y, stiffness: 6000.0, damping: 100.0, limits: [-0.2, 0.2]}
      length: 0.12
      mass: 30.0
      com: [0, 0, 0.06]
      inertia: [0.6, 0.6, 0.9, 0, 0, 0]
  mounts:                                # arm bases 1.14 m above the floor, 0.6 m apart
    - urdf: example-robot-data:ur_description/urdf/ur10_robot.urdf
      prefix: left_
      parent: torso
      pose: {xyz: [-0.30, 0, 0.12], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
    - urdf: example-robot-data:ur_description/urdf/ur10_robot.urdf
      prefix: right_
      parent: torso
      pose: {xyz: [0.30, 0, 0.12]}
frames:                                  # tool points on the flange axes
  - {name: left_tool, parent: left_tool0, xyz: [0, 0, 0.045]}
  - {name: right_tool, parent: right_tool0, xyz: [0, 0, 0.045]}
support_frame: left_tool
task_frame: right_tool
