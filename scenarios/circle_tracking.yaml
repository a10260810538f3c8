# Right-arm circular trajectory tracking (thesis Sec. 2.4, Figs. 2.6-2.8): the right tool follows a
# 0.15 m circle in the vertical y-z plane, period 1.2 s; the arm reference is the inverse kinematics
# of the circle assuming a fixed base. Proposed (2.17)+(2.20) vs impedance (2.27) vs no vibration control.
name: circle_tracking
robot: ../robots/mast_iiwa.yaml
duration: 6.0
dt: 0.001
record_every: 10
controllers: [proposed, impedance, no_vibration_control]
trajectory: {type: circle, arm: right, radius: 0.15, plane: yz, period: 1.2, ramp: 1.0}
