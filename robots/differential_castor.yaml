# A differential drive with a passive rear castor for balance: two fixed, driven wheels on an
# axle through the origin, and a castor whose swivel axis is 0.3 m behind it, its wheel
# trailing d = 0.04 m behind the swivel. A castor puts no constraint on the body; it only
# swivels to follow.
# Wheel order: left, right (driven: the --omega values), castor. Units: metres, degrees.
# Motor limits: a 12 V gearmotor of 6000 rpm through 30:1 turns the wheel at 200 rpm = 20.9 rad/s
# (2.1 m/s at the 0.1 m rim).
# max_accel 40 rad/s^2: 4 m/s^2 at the rim, full speed in half a second.
name: differential_castor
description: differential drive (track 0.4 m, a = 0.1 m) with a passive rear castor
body: {length: 0.55, width: 0.45, dx: -0.1}   # the castor sits under the rear
wheels:
  - {name: left,   type: fixed,  a: 0.1,  dx: 0.0,  dy: 0.2, max_speed: 20.9, max_accel: 40}
  - {name: right,  type: fixed,  a: 0.1,  dx: 0.0,  dy: -0.2, max_speed: 20.9, max_accel: 40}
  - {name: castor, type: castor, a: 0.03, dx: -0.3, dy: 0.0, d: 0.04}
