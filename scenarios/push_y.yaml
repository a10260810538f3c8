# External push on the platform (thesis Sec. 2.5.2, Fig. 2.12), direction y: a 300 N half-sine
# force on the stage end for 0.3 s (about 57 N s), arms holding their posture; x_s error with the
# stage control (proposed) vs without it (stage locked: the mast is damped only by B_f).
name: push_y
robot: ../robots/mast_iiwa.yaml
duration: 6.0
dt: 0.001
record_every: 10
controllers: [proposed, impedance, no_vibration_control]
trajectory: {type: hold}
disturbance:
  - {frame: stage_end, force: [0, 300, 0], start: 0.2, duration: 0.3, shape: half_sine}
