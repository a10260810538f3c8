# wrenchplan robot spec: dual Franka Panda on a 4-DoF elastic kinematic chain (thesis Sec. 3.7, Table 3.1)
# Units: SI. Flexible joints are revolute: K_f in N m/rad, B_f in N m s/rad; limits in rad and N m.
# dual_panda.urdf: the model of dual_panda_base.yaml, kept byte for byte for the reference plans
# (python robots/build_dual_panda.py --check verifies it).
name: dual_panda
urdf: dual_panda.urdf          # relative to this file
package_dirs: [example-robot-data]   # 'example-robot-data' = the installed package's share folder
flexible_joints: [base_j1, base_j2, base_j3, base_j4]
K_f: [1439.8, 1801.13, 1323.35, 2156.89]   # N m/rad, diagonal (a full matrix is allowed)
B_f: [17.22, 34.07, 23.03, 45.45]          # N m s/rad
actuated_joints: [left_panda_joint1, left_panda_joint2, left_panda_joint3, left_panda_joint4,
                  left_panda_joint5, left_panda_joint6, left_panda_joint7,
                  right_panda_joint1, right_panda_joint2, right_panda_joint3, right_panda_joint4,
                  right_panda_joint5, right_panda_joint6, right_panda_joint7]
support_frame: left_tool       # support hand contact point (spherical joint tool / flat contact pad)
task_frame: right_tool         # task tool tip
torque_limits: {}       # optional overrides: {joint: [min, max]} in N m; default +/- URDF effort
position_limits: {}     # optional overrides: {joint: [lower, upper]} in rad; default URDF limits
K_a_bounds:             # active stiffness bounds, proportional to the torque limit half-range tau_lim
  min_per_tau_lim: 1.0  # K_a_min = 1.0 * tau_lim   [N m/rad per N m]
  max_per_tau_lim: 12.0 # K_a_max = 12.0 * tau_lim
collision:              # pairs not checked for collision: the Panda SRDF, mapped to both arms
  srdf: example-robot-data:panda_description/srdf/panda.srdf
  srdf_prefixes: [left_, right_]
