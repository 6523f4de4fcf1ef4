# A car-like robot (Ackermann steering): a fixed, driven rear axle and two steered, passive
# front wheels. The body origin is the middle of the rear axle, so the robot cannot move
# sideways there (v = 0) and turns about a point on the rear axle's line.
# Wheelbase L = 0.3 m (front axle at dx = 0.3), track 0.2 m, wheel radius 0.05 m.
# For a turn of radius R (left positive) the steering angles are the Ackermann closed form
#   tan(delta_front_left) = L / (R - track/2),  tan(delta_front_right) = L / (R + track/2).
# theta of a steered wheel is its steering angle at rest (here straight ahead).
# Wheel order: rear_left, rear_right (driven: the --omega values), front_left, front_right.
# Units: metres, angles in degrees.
# Limits: rear motor 3000 rpm through 10:1 = 300 rpm = 31.4 rad/s at the wheels (1.57 m/s);
# its steering turns the front wheels at most 40 degrees either way (minimum turning radius
# 0.3 / tan 40 deg + 0.1 = 0.46 m). No max_steer_rate: the schedules here steer at once.
name: car
description: Ackermann car-like robot, wheelbase 0.3 m, track 0.2 m, rear-wheel drive
body: {length: 0.45, width: 0.26, dx: 0.15}   # centred between the axles
wheels:
  - {name: rear_left,   type: fixed,   a: 0.05, dx: 0.0, dy: 0.1, max_speed: 31.4}
  - {name: rear_right,  type: fixed,   a: 0.05, dx: 0.0, dy: -0.1, max_speed: 31.4}
  - {name: front_left,  type: steered, driven: false, a: 0.05, dx: 0.3, dy: 0.1, max_steer: 40}
  - {name: front_right, type: steered, driven: false, a: 0.05, dx: 0.3, dy: -0.1, max_steer: 40}
