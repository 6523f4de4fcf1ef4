# A three-wheel omni ("kiwi") drive: omni wheels (phi = 0: rollers let each wheel slide freely
# along its axle) 120 degrees apart on a circle of radius L = 0.2 m, each driving tangentially
# (theta = position angle + 90 degrees), wheel radius 0.05 m.
#   omega_i = (-sin(alpha_i) u + cos(alpha_i) v + L r) / a,   alpha = 60, 180, 300 degrees
# which is Modern Robotics' three-omniwheel H(0) (ch. 13.2) with its wheels at those angles.
# Wheel order (matrix rows, --omega): front_left, rear, front_right.
# Units: metres, angles in degrees.
# Motor limits: a 12 V gearmotor of 3000 rpm through 10:1 turns the wheel at 300 rpm = 31.4 rad/s.
name: omni3
description: three-wheel omni (kiwi) drive, wheels 120 deg apart on a 0.2 m circle, a = 0.05 m
body: {length: 0.36, width: 0.36}
wheels:
  - {name: front_left,  a: 0.05, theta: 150, dx: 0.1,  dy: 0.17320508075688773, phi: 0, max_speed: 31.4}
  - {name: rear,        a: 0.05, theta: 270, dx: -0.2, dy: 0.0,                 phi: 0, max_speed: 31.4}
  - {name: front_right, a: 0.05, theta: 30,  dx: 0.1,  dy: -0.17320508075688773, phi: 0, max_speed: 31.4}
