# wrenchplan robot spec (issue 21 stock benchmark): a mixed pair on an elastic base, declared only in
# YAML: a UR5 (ur5_robot.urdf) as the supporting arm and a Franka Panda (panda.urdf, the hand removed)
# as the tool arm, both unedited from example-robot-data.
# Bare flanges: the UR5's tool0 and the Panda's panda_link8 (its flange, the hand's mounting face).
# Collision pairs: each arm's own SRDF from example-robot-data, mapped to its mount's prefix (a
# mount's `srdf:`); no hand-written pairs. The pairs between the arms are all checked.
# URDF torque limits: UR5 150/28 N m, Panda 87 N m (joints 1-4), 12 N m (5-7); payloads 5 / 3 kg.
# ur5_panda_tool.yaml is the variant with the tool points moved out as the unreachable answer says.
name: ur5_panda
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
support_frame: left_tool0
task_frame: right_panda_link8
