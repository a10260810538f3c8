# wrenchplan robot spec (issue 21 stock benchmark): a mixed pair on an elastic base, declared only in
# YAML: a UR10 (ur10_robot.urdf) as the supporting arm and a UFactory xArm7 (xarm7.urdf) as the tool
# arm, both unedited from example-robot-data.
# Bare flanges: the UR10's tool0 and the xArm7's link_eef. No collision pairs declared: a solve sets
# them up automatically for the composed robot (both arms and the pairs between them).
# URDF torque limits: UR10 330/150/54 N m, xArm7 50/30/20 N m; payloads 10 / 3.5 kg.
# ur10_xarm7_tool.yaml is the variant with the tool points moved out as the unreachable answer says.
name: ur10_xarm7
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
support_frame: left_tool0
task_frame: right_link_eef
