# wrenchplan robot spec: dual_z1.yaml with the contact points moved out of the hands, as the unreachable
# answer of tasks/stock/dual_z1_wall.yaml says:
#   support frame: "move the frame left_flange out along its z by >= 37 mm"; task frame: >= 36 mm
#   37 mm is not enough (the IK stops 0.1-2 mm short, see BENCHMARKS.md): 40 mm for both arms
# Tool points 40 mm beyond the flanges. Otherwise as dual_z1.yaml.
name: dual_z1_tool
base:
  root: world
  origin: {xyz: [0, 0, 0.30]}
  segments:
    - name: mast                         # a light column on a compliant mount (universal joint: x then y)
      joint: {name: base_u, type: universal, stiffness: [2000.0, 2000.0], damping: [40.0, 40.0], limits: [-0.2, 0.2]}
      length: 0.70
      mass: 10.0
      com: [0, 0, 0.35]
      inertia: [0.4, 0.4, 0.03, 0, 0, 0]
    - name: torso                        # the shoulder plate, pitching on the column
      joint: {name: base_j, type: revolute, axis: y, stiffness: 1500.0, damping: 25.0, limits: [-0.2, 0.2]}
      length: 0.10
      mass: 8.0
      com: [0, 0, 0.05]
      inertia: [0.15, 0.15, 0.2, 0, 0, 0]
  mounts:                                # arm bases 1.20 m above the floor, 0.4 m apart
    - urdf: example-robot-data:z1_description/urdf/z1.urdf
      prefix: left_
      parent: torso
      pose: {xyz: [-0.20, 0, 0.10], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
      remove_links: [gripperStator]      # the gripper (and its moving jaw)
    - urdf: example-robot-data:z1_description/urdf/z1.urdf
      prefix: right_
      parent: torso
      pose: {xyz: [0.20, 0, 0.10]}
      remove_links: [gripperStator]
frames:                                  # the bare flanges: z along link06's x, at the mounting face
  - {name: left_flange, parent: left_link06, xyz: [0.051, 0, 0], rpy: [0, 1.5707963267948966, 0]}
  - {name: right_flange, parent: right_link06, xyz: [0.051, 0, 0], rpy: [0, 1.5707963267948966, 0]}
  - {name: left_tool, parent: left_flange, xyz: [0, 0, 0.040]}
  - {name: right_tool, parent: right_flange, xyz: [0, 0, 0.040]}
support_frame: left_tool
task_frame: right_tool
