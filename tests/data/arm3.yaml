# 3-DoF fixed-base revolute arm (no flexible joints, no support contact): pycapacity cross-check.
name: arm3
urdf: arm3.urdf
package_dirs: []
flexible_joints: []
actuated_joints: [j1, j2, j3]
support_frame: base_link     # required by the spec; the tests run without the support contact
task_frame: tool
