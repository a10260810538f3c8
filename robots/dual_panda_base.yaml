# wrenchplan robot spec: the dual Franka Panda of dual_panda.yaml, declared through `base:`
# (thesis Sec. 3.7, Fig. 2.3, Table 3.1): no generated URDF, the model is composed from this file.
# Units: SI. Elastic base joints are revolute: stiffness in N m/rad, damping in N m s/rad.
# It gives the same model as dual_panda.urdf (tests/test_robot_compose.py checks masses,
# inertias, joint placements and gravity torques to 1e-9).
name: dual_panda_base
base:
  root: world
  origin: {xyz: [0, 0, 0.3]}         # pedestal: the first elastic joint 0.30 m above the floor
  origin_link: pedestal_top
  segments:                          # bottom up; each segment hangs from its joint
    # Table 3.1 inertias are given in a frame whose x axis runs along the link:
    # inertia_rpy [0, -pi/2, 0] maps it onto the mast's z axis. Ixy = 1.83e-3 of links 1 and 3
    # is set to 0 (the tensor is not positive definite otherwise).
    - name: base_link1
      joint: {name: base_j1, type: revolute, axis: x, stiffness: 1439.8, damping: 17.22, limits: [-0.3, 0.3]}
      length: 0.258                  # m, to the next joint along z
      mass: 0.49                     # kg
      com: [0, 0, 0.129]             # m
      inertia: [1.54e-4, 3.0e-3, 3.0e-3, 0.0, -1.4e-5, 0.0]   # [ixx, iyy, izz, ixy, ixz, iyz] kg m^2
      inertia_rpy: [0, -1.5707963267948966, 0]
    - name: base_link2
      joint: {name: base_j2, type: revolute, axis: y, stiffness: 1801.13, damping: 34.07, limits: [-0.3, 0.3]}
      length: 0.098
      mass: 2.38
      com: [0, 0, 0.049]
      inertia: [8.9e-2, 4.5e-2, 4.5e-2, 2.17e-5, 2.5e-7, 2.1e-7]
      inertia_rpy: [0, -1.5707963267948966, 0]
    - name: base_link3
      joint: {name: base_j3, type: revolute, axis: x, stiffness: 1323.35, damping: 23.03, limits: [-0.3, 0.3]}
      length: 0.258
      mass: 0.49
      com: [0, 0, 0.129]
      inertia: [1.54e-4, 3.0e-3, 3.0e-3, 0.0, -1.4e-5, 0.0]
      inertia_rpy: [0, -1.5707963267948966, 0]
    - name: base_link4               # the torso
      joint: {name: base_j4, type: revolute, axis: y, stiffness: 2156.89, damping: 45.45, limits: [-0.3, 0.3]}
      length: 0.14
      mass: 33.70
      com: [0, 0, 0.095]
      inertia: [2.02, 0.63, 1.51, 0.0, -1.31e-5, -3.0e-3]
      inertia_rpy: [0, -1.5707963267948966, 0]
  mounts:                            # two stock Pandas, fingers removed, on the torso
    - urdf: example-robot-data:panda_description/urdf/panda.urdf
      prefix: left_
      parent: base_link4
      pose: {xyz: [-0.25, 0, 0.14], rpy: [0, 0, 3.141592653589793]}   # faces -x (the support wall)
      remove_links: [panda_leftfinger, panda_rightfinger]
    - urdf: example-robot-data:panda_description/urdf/panda.urdf
      prefix: right_
      parent: base_link4
      pose: {xyz: [0.25, 0, 0.14]}
      remove_links: [panda_leftfinger, panda_rightfinger]
frames:                              # contact frames at the tool centre points
  - {name: left_tool, parent: left_panda_hand_tcp}
  - {name: right_tool, parent: right_panda_hand_tcp}
# flexible_joints, K_f, B_f: the base's elastic joints (base_j1..4) come first automatically
# actuated_joints: default = every joint neither flexible nor locked (the 14 arm joints)
support_frame: left_tool
task_frame: right_tool
K_a_bounds: {min_per_tau_lim: 1.0, max_per_tau_lim: 12.0}
collision:              # pairs not checked for collision: the Panda SRDF, mapped to both arms
  srdf: example-robot-data:panda_description/srdf/panda.srdf
  srdf_prefixes: [left_, right_]
