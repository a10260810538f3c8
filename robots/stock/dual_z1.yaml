# wrenchplan robot spec (issue 21 stock benchmark): two Unitree Z1 arms of example-robot-data (z1.urdf,
# unedited; the stock gripper removed with its link gripperStator) on an elastic base, declared only in YAML.
# Bare flanges: link06's mounting face, where the stock gripper is bolted (51 mm along link06's x, the
# approach axis), as spec frames with zero offset from that face and z turned onto x. No collision pairs
# declared (set up automatically at solve; the shipped z1.srdf disables none).
# URDF torque limits: 60 N m (joint 2), 30 N m (the others); payload 2 kg.
# dual_z1_tool.yaml is the variant with the tool points moved out as the unreachable answer says.
name: dual_z1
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
support_frame: left_flange
task_frame: right_flange
