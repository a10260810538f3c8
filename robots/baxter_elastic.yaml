# wrenchplan robot spec: Rethink Baxter (the stock example-robot-data URDF, unedited) on an
# elastic 2-DoF base, declared only here: the pedestal stands on a compliant mobile platform
# whose suspension acts as a universal joint (two revolute joints, x then y) with stiffness and
# damping, pivot 0.10 m above the floor. Head pan and the four gripper fingers are locked.
# Units: SI; base stiffness in N m/rad, damping in N m s/rad. Gravity softens the base by
# m g h = 1283 N m/rad (dg/dq at neutral, 177 kg): 6000 N m/rad leaves 4717 N m/rad.
name: baxter_elastic
base:
  root: world
  origin: {xyz: [0, 0, 0.10]}       # the suspension's pivot, 0.10 m above the floor
  segments:
    - name: platform                  # the mobile platform above the pivot (Baxter's pedestal is in its URDF)
      joint: {name: base_u, type: universal, stiffness: [6000.0, 6000.0], damping: [120.0, 120.0],
              limits: [-0.2, 0.2]}    # -> flexible joints base_u_x, base_u_y
      length: 0.83                    # m: pivot to Baxter's base frame (0.93 m above the floor)
      mass: 40.0                      # kg
      com: [0, 0, 0.05]               # m
      inertia: [1.2, 1.2, 2.0, 0.0, 0.0, 0.0]   # [ixx, iyy, izz, ixy, ixz, iyz] kg m^2 about the COM
  mounts:
    - urdf: example-robot-data:baxter_description/urdf/baxter.urdf
      prefix: ""                      # keep Baxter's own link and joint names
      parent: platform
      pose: {xyz: [0, 0, 0.83]}
locked_joints:                        # exact names or glob patterns, value in rad or m
  head_pan: 0.0
  "?_gripper_*_finger_joint": 0.0     # the four finger joints, closed
frames:                               # tool points 2 cm beyond the gripper frames, past the closed fingertips
  - {name: left_tool, parent: left_gripper, xyz: [0, 0, 0.02]}
  - {name: right_tool, parent: right_gripper, xyz: [0, 0, 0.02]}
support_frame: left_tool              # the left hand props on the support surface
task_frame: right_tool                # the right hand's tool
K_a_bounds: {min_per_tau_lim: 1.0, max_per_tau_lim: 12.0}
collision:              # pairs not checked for collision (the SRDF of the stock Baxter)
  srdf: example-robot-data:baxter_description/srdf/baxter_manipulation.srdf
