# wrenchplan robot spec: dual_ur5.yaml with the contact points moved out of the hands, as the unreachable
# answer of tasks/stock/dual_ur5_wall.yaml says:
#   task frame: "move the frame right_tool0 out along its z by >= 40 mm"
#   support frame: left_tool0 >= 39 mm (`wrenchplan robot` says >= 39 mm for both: 39 mm is not enough, see BENCHMARKS.md)
#   the larger, 40 mm, for both arms (a 40 mm probe or pad)
# Tool points 40 mm beyond the flanges. Otherwise as dual_ur5.yaml.
name: dual_ur5_tool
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
frames:                                  # tool points on the flange axes
  - {name: left_tool, parent: left_tool0, xyz: [0, 0, 0.040]}
  - {name: right_tool, parent: right_tool0, xyz: [0, 0, 0.040]}
support_frame: left_tool
task_frame: right_tool
