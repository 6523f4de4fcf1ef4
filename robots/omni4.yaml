# A four-wheel omni drive in X layout: omni wheels (phi = 0) at 45, 135, 225 and 315 degrees on
# a circle of radius L = 0.25 m, each driving tangentially (theta = position angle + 90 deg),
# wheel radius 0.05 m. Four wheels for three motions: speeds along (1, -1, 1, -1) fight.
#   omega_i = (-sin(alpha_i) u + cos(alpha_i) v + L r) / a
# Wheel order (matrix rows, --omega): front_left, rear_left, rear_right, front_right.
# Units: metres, angles in degrees.
# Motor limits: a 12 V gearmotor of 3000 rpm through 10:1 turns the wheel at 300 rpm = 31.4 rad/s.
name: omni4
description: four-wheel X-layout omni drive, wheels on a 0.25 m circle, a = 0.05 m
body: {length: 0.4, width: 0.4}
wheels:
  - {name: front_left,  a: 0.05, theta: 135, dx: 0.17677669529663687,  dy: 0.17677669529663687,  phi: 0, max_speed: 31.4}
  - {name: rear_left,   a: 0.05, theta: 225, dx: -0.17677669529663687, dy: 0.17677669529663687,  phi: 0, max_speed: 31.4}
  - {name: rear_right,  a: 0.05, theta: 315, dx: -0.17677669529663687, dy: -0.17677669529663687, phi: 0, max_speed: 31.4}
  - {name: front_right, a: 0.05, theta: 45,  dx: 0.17677669529663687,  dy: -0.17677669529663687, phi: 0, max_speed: 31.4}
