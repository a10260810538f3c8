# wrenchplan robot spec (issue 21 stock benchmark): two UFactory xArm7 arms of example-robot-data
# (xarm7.urdf, unedited) on an elastic base, declared only in YAML.
# Bare flanges: the URDF's link_eef (on link7, zero offset, z out of the flange). No collision pairs
# declared (set up automatically at solve; example-robot-data ships an xarm7.srdf, deliberately unused).
# URDF torque limits: 50 N m (joints 1-2), 30 N m (3-5), 20 N m (6-7); payload 3.5 kg.
# dual_xarm7_tool.yaml is the variant with the tool points moved out as the unreachable answer says.
name: dual_xarm7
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
support_frame: left_link_eef
task_frame: right_link_eef
