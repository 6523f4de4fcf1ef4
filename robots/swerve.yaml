# A four-module swerve drive: every module is a steered, driven wheel, so the base can
# translate and turn at once. Modules at (+-0.25, +-0.25) m, wheel radius 0.05 m.
# `wheelsim inverse robots/swerve.yaml --twist 0,0,1` turns every module tangent to its
# circle about the centre; a module never turns more than 90 degrees, it reverses instead.
# Wheel order (--omega): front_left, front_right, rear_left, rear_right (WPILib's order).
# Units: metres, angles in degrees.
# Limits: an FRC swerve module of the MK4i L2 kind: a 6380 rpm motor (Falcon 500 free speed)
# through 6.75:1 drives the wheel at 945 rpm = 99 rad/s (4.95 m/s at this 0.05 m rim); its
# steering gear of 150/7:1 turns the module at 298 rpm, about 1780 deg/s. max_accel 200 rad/s^2
# (10 m/s^2 at the rim, about what the tyres' grip allows).
name: swerve
description: four-module swerve drive, modules at (+-0.25, +-0.25) m, a = 0.05 m
body: {length: 0.6, width: 0.6}
wheels:
  - {name: front_left,  type: steered, a: 0.05, dx: 0.25,  dy: 0.25, max_speed: 99, max_accel: 200, max_steer_rate: 1780}
  - {name: front_right, type: steered, a: 0.05, dx: 0.25,  dy: -0.25, max_speed: 99, max_accel: 200, max_steer_rate: 1780}
  - {name: rear_left,   type: steered, a: 0.05, dx: -0.25, dy: 0.25, max_speed: 99, max_accel: 200, max_steer_rate: 1780}
  - {name: rear_right,  type: steered, a: 0.05, dx: -0.25, dy: -0.25, max_speed: 99, max_accel: 200, max_steer_rate: 1780}
