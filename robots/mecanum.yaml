# The seed's four-wheel mecanum drive (chapter 3, eq. 3.5-3.6, Figure 18), exactly as its
# matrices have it: a = 0.3 m, wheels 2d = 0.4 m apart across and 2l = 0.6 m along.
# Wheel order (matrix rows, --omega, CSV columns) follows the seed's matrices, which place the
# wheels at (l, d), (-l, d), (-l, -d), (l, -d): front-left, rear-left, rear-right, front-right
# (its prose numbers them differently; see docs/design.md on the seed).
# Roller angles +45, -45, +45, -45 in that order give a yaw column of +-(l - d)/a: this robot
# turns weakly (scaled condition number 3.6) and would be singular in yaw if l = d. See
# mecanum_x.yaml for the standard X layout.
#   wheelsim run robots/mecanum.yaml --omega 1.5,-1.5,1.5,-1.5   -> strafes 4.5 m along +y in 10 s
# Units: metres, angles in degrees.
# Motor limits (DESIGN.md section 13): a motor rated 3000 rpm through a 50:1 gearbox turns the
# wheel at 60 rpm = 2 pi rad/s, so max_speed 6.28 rad/s (1.88 m/s at the 0.3 m rim).
# (No max_accel here: the mission's run below starts at full speed, as the seed's does.)
name: mecanum
description: the seed's 4-wheel mecanum (chapter 3), rollers +45/-45/+45/-45, weak in yaw
body: {length: 0.8, width: 0.6}
wheels:
  - {name: front_left,  a: 0.3, theta: 0, dx: 0.3,  dy: 0.2,  phi: 45, max_speed: 6.28}
  - {name: rear_left,   a: 0.3, theta: 0, dx: -0.3, dy: 0.2,  phi: -45, max_speed: 6.28}
  - {name: rear_right,  a: 0.3, theta: 0, dx: -0.3, dy: -0.2, phi: 45, max_speed: 6.28}
  - {name: front_right, a: 0.3, theta: 0, dx: 0.3,  dy: -0.2, phi: -45, max_speed: 6.28}
