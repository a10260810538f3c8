# wrenchplan robot spec: tiny all-prismatic test robot (hand-computable polytopes)
# Units: all joints are PRISMATIC, so K_f is in N/m, B_f in N s/m, torque (force) limits in N,
# position limits in m, and K_a bounds in N/m per N.
name: tiny
urdf: tiny.urdf                # relative to this file
package_dirs: []               # no meshes
flexible_joints: [flex_x]
K_f: [2000.0]                  # N/m, diagonal (a full matrix is allowed)
B_f: [20.0]                    # N s/m
actuated_joints: [l_x, l_y, l_z, r_x, r_y, r_z]
support_frame: l_hand
task_frame: r_tool
torque_limits: {}       # optional overrides: {joint: [min, max]} in N; default +/- URDF effort (100 N)
position_limits: {}     # optional overrides: {joint: [lower, upper]} in m; default URDF limits
K_a_bounds:             # active stiffness bounds, proportional to the force limit half-range tau_lim
  min_per_tau_lim: 1.0  # K_a_min = 1.0 * tau_lim   [N/m per N]
  max_per_tau_lim: 50.0 # K_a_max = 50.0 * tau_lim
