# A bad layout, kept to show what one looks like: the seed's roller signs (an "O" layout,
# rollers pointing around the centre) on a square base, l = d = 0.2 m. The yaw column of M is
# +-(l - d)/a = 0: no wheel speeds turn this robot. `wheelsim info` says it is singular and
# names the lost direction (yaw r).
# Wheel order: front_left, rear_left, rear_right, front_right (as robots/mecanum.yaml).
# Units: metres, angles in degrees.
# Motor limits: a 12 V gearmotor of 3000 rpm through 10:1 turns the wheel at 300 rpm = 31.4 rad/s.
name: mecanum_o_square
description: O-layout mecanum on a square base (l = d), singular in yaw
wheels:
  - {name: front_left,  a: 0.05, dx: 0.2,  dy: 0.2,  phi: 45, max_speed: 31.4}
  - {name: rear_left,   a: 0.05, dx: -0.2, dy: 0.2,  phi: -45, max_speed: 31.4}
  - {name: rear_right,  a: 0.05, dx: -0.2, dy: -0.2, phi: 45, max_speed: 31.4}
  - {name: front_right, a: 0.05, dx: 0.2,  dy: -0.2, phi: -45, max_speed: 31.4}
