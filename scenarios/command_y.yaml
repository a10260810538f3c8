# User command tracking (thesis Sec. 2.5.2, Fig. 2.13), direction y: both tools move back and
# forth 0.15 m along y, period 1.5 s (a teleoperation command), with and without the stage control.
name: command_y
robot: ../robots/mast_iiwa.yaml
duration: 6.0
dt: 0.001
record_every: 10
controllers: [proposed, impedance, no_vibration_control]
trajectory: {type: line, arm: both, direction: [0, 1, 0], amplitude: 0.15, period: 1.5, ramp: 0.5}
