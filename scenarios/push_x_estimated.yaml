# The push of push_x.yaml (300 N half-sine on the stage end, thesis Fig. 2.12) with the
# controllers running on the IMU estimate of the mast (thesis Sec. 2.3.4: (2.24) placement,
# (2.25)/(2.26) estimate) instead of its true state: 4 IMUs, all 12 modes (2 IMUs with 4 modes
# degrade the loop, see the README), 0.02 deg tilt / 0.05 deg/s rate noise.
name: push_x_estimated
robot: ../robots/mast_iiwa.yaml
duration: 6.0
dt: 0.001
record_every: 10
controllers: [proposed, no_vibration_control]
trajectory: {type: hold}
disturbance:
  - {frame: stage_end, force: [300, 0, 0], start: 0.2, duration: 0.3, shape: half_sine}
estimator: {imus: 4, modes: 12, method: modal-map, tilt_noise_deg: 0.02, rate_noise_deg_s: 0.05, training_duration: 30}
