# wrenchplan robot spec (issue 21 stock benchmark): two Universal Robots UR5 arms of example-robot-data
# (ur5_robot.urdf, unedited) on an elastic base, declared only in YAML.
# Bare flanges: the contact frames are the URDF's own tool0 (the flange centre, z out of the flange).
# No collision pairs declared: a solve sets them up automatically (designed overlaps such as
# base_link/upper_arm_link, pairs that never meet), see README "Collision pairs".
# The flanges are too close to the wrist housing (wrist_3_link's collision body reaches past them):
# `wrenchplan robot` warns, `solve` answers unreachable with the offset; dual_ur5_tool.yaml is the fix.
# Units: SI; base stiffness N m/rad, damping N m s/rad. URDF torque limits: 150 N m (joints 1-3),
# 28 N m (wrist); payload 5 kg.
name: dual_ur5
base:
  root: world
  origin: {xyz: [0, 0, 0.30]}            # the base's pivot 0.30 m above the floor
  segments:                              # bottom up
    - name: mast                         # a slender column on a compliant mount (universal joint: x then y)
      joint: {name: base_u, type: universal, stiffness: [3000.0, 3000.0], damping: [60.0, 60.0], limits: [-0.2, 0.2]}
      length: 0.60
      mass: 15.0
      com: [0, 0, 0.30]
      inertia: [0.5, 0.5, 0.05, 0, 0, 0]
    - name: torso                        # the shoulder plate, twisting on the column (torsion spring)
      joint: {name: base_z, type: revolute, axis: z, stiffness: 2500.0, damping: 40.0, limits: [-0.2, 0.2]}
      length: 0.10
      mass: 20.0
      com: [0, 0, 0.05]
      inertia: [0.4, 0.4, 0.6, 0, 0, 0]
  mounts:                                # the arm bases 1.10 m above the floor, 0.5 m apart
    - urdf: example-robot-data:ur_description/urdf/ur5_robot.urdf
      prefix: left_
      parent: torso
      pose: {xyz: [-0.25, 0, 0.10], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
    - urdf: example-robot-data:ur_description/urdf/ur5_robot.urdf
      prefix: right_
      parent: torso
      pose: {xyz: [0.25, 0, 0.10]}                                     # faces +x (the task wall)
support_frame: left_tool0
task_frame: right_tool0
