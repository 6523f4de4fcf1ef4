# A four-wheel skid-steer with honest standard wheels (`fixed`: no sideways sliding). Four
# wheels that cannot slide and do not share an axle can only turn by skidding; wheelsim's
# least squares gives the twist that skids least, r = a d (w_right - w_left) / (2 (d^2 + l^2)),
# and reports each wheel's rolling and side slip.
# Wheelbase 0.4 m (l = 0.2), track 0.5 m (d = 0.25), wheel radius 0.1 m, as skid_steer.yaml.
# Wheel order: front_left, rear_left, rear_right, front_right. Units: metres, degrees.
# Motor limits: a 12 V gearmotor of 6000 rpm through 30:1 turns the wheel at 200 rpm = 20.9 rad/s
# (2.1 m/s at the 0.1 m rim).
name: skid_steer_fixed
description: four-wheel skid-steer with wheels that cannot slide; it turns only by skidding
body: {length: 0.6, width: 0.5}
wheels:
  - {name: front_left,  type: fixed, a: 0.1, dx: 0.2,  dy: 0.25, max_speed: 20.9}
  - {name: rear_left,   type: fixed, a: 0.1, dx: -0.2, dy: 0.25, max_speed: 20.9}
  - {name: rear_right,  type: fixed, a: 0.1, dx: -0.2, dy: -0.25, max_speed: 20.9}
  - {name: front_right, type: fixed, a: 0.1, dx: 0.2,  dy: -0.25, max_speed: 20.9}
