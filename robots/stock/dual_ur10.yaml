# wrenchplan robot spec (issue 21 stock benchmark): two Universal Robots UR10 arms of example-robot-data
# (ur10_robot.urdf, unedited) on an elastic base, declared only in YAML.
# Bare flanges (the URDF's tool0); no collision pairs declared (set up automatically at solve).
# URDF torque limits: 330 N m (joints 1-2), 150 N m (elbow), 54 N m (wrist); payload 10 kg.
# The flanges sit inside the wrist housing by the collision capsules: dual_ur10_tool.yaml is the fix.
name: dual_ur10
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
support_frame: left_tool0
task_frame: right_tool0
