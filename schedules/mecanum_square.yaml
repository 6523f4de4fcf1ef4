# A 0.6 m square without turning, for robots/mecanum.yaml: the twist segments suit any holonomic
# robot, but the last one gives wheel speeds in mecanum.yaml's wheel order and roller signs
# (on robots/mecanum_x.yaml it turns the robot 14 degrees instead of strafing):
#   wheelsim run robots/mecanum.yaml --schedule schedules/mecanum_square.yaml
# Segments run one after another; each holds its twist (u, v m/s; r rad/s, body frame)
# or wheel speeds (rad/s, robot-file order) for `duration` seconds (a whole number of --dt).
segments:
  - {duration: 2.0, twist: [0.3, 0.0, 0.0]}      # forward
  - {duration: 2.0, twist: [0.0, 0.3, 0.0]}      # strafe left
  - {duration: 2.0, twist: [-0.3, 0.0, 0.0]}     # back
  - {duration: 2.0, omega: [-1.0, 1.0, -1.0, 1.0]}   # strafe right: v = a/4 (w1 - w2 + w3 - w4) = -0.3 m/s
