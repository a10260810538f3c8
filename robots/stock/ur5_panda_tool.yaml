# wrenchplan robot spec: ur5_panda.yaml with the contact points moved out of the hands, as the unreachable
# answer of tasks/stock/ur5_panda_wall.yaml says:
#   support frame: "move the frame left_tool0 out along its z by >= 39 mm"; task frame: right_panda_link8 >= 38 mm
#   40 mm for both arms
# Tool points 40 mm beyond the flanges. Otherwise as ur5_panda.yaml.
name: ur5_panda_tool
base:
  root: world
  origin: {xyz: [0, 0, 0.30]}
  segments:
    - name: mast
      joint: {name: base_u, type: universal, stiffness: [3000.0, 3000.0], damping: [60.0, 60.0], limits: [-0.2, 0.2]}
      length: 0.60
      mass: 15.0
      com: [0, 0, 0.30]
      inertia: [0.5, 0.5, 0.05, 0, 0, 0]
    - name: torso
      joint: {name: base_z, type: revolute, axis: z, stiffness: 2500.0, damping: 40.0, limits: [-0.2, 0.2]}
      length: 0.10
      mass: 20.0
      com: [0, 0, 0.05]
      inertia: [0.4, 0.4, 0.6, 0, 0, 0]
  mounts:                                # arm bases 1.10 m above the floor, 0.5 m apart
    - urdf: example-robot-data:ur_description/urdf/ur5_robot.urdf
      prefix: left_
      parent: torso
      pose: {xyz: [-0.25, 0, 0.10], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
      srdf: example-robot-data:ur_description/srdf/ur5.srdf
    - urdf: example-robot-data:panda_description/urdf/panda.urdf
      prefix: right_
      parent: torso
      pose: {xyz: [0.25, 0, 0.10]}
      remove_links: [panda_hand]         # the hand with its fingers and tcp: the bare flange panda_link8
      srdf: example-robot-data:panda_description/srdf/panda.srdf
frames:                                  # tool points on the flange axes
  - {name: left_tool, parent: left_tool0, xyz: [0, 0, 0.040]}
  - {name: right_tool, parent: right_panda_link8, xyz: [0, 0, 0.040]}
support_frame: left_tool
task_frame: right_tool
