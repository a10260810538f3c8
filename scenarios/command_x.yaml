# User command tracking (thesis Sec. 2.5.2, Fig. 2.13), direction x: both tools move back and
# forth 0.15 m along x, period 1.5 s (a teleoperation command), with and without the stage control.
name: command_x
robot: ../robots/mast_iiwa.yaml
duration: 6.0
dt: 0.001
record_every: 10
controllers: [proposed, impedance, no_vibration_control]
trajectory: {type: line, arm: both, direction: [1, 0, 0], amplitude: 0.15, period: 1.5, ramp: 0.5}
