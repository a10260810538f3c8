# Tiny prismatic robot (robots/tiny.yaml): hand-computable polytopes.
name: tiny_box
robot: ../../robots/tiny.yaml
task:
  position: [0.2, 0.0, 0.5]
  space: force
wrench_set:
  type: box
  nominal: [10.0, 0.0, 0.0]
  half_widths: [5.0, 5.0, 5.0]
support:
  surface: plane
  point: [-0.2, 0.0, 0.5]
  normal: [-1.0, 0.0, 0.0]
contact:
  type: bilateral
  alpha: 50.0
