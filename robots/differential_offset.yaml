# A differential drive whose axle is 0.15 m behind the body origin (the body's centre), with
# standard (`fixed`) wheels that cannot slide sideways. Because the axle is off the origin
# the origin moves sideways when the robot turns: v = -dx_axle * r = 0.15 r. The seed's
# roller model would let the wheels slide and get this wrong.
# Wheel order: left, right. Track 0.4 m, wheel radius 0.1 m. Units: metres, degrees.
# Motor limits: a 12 V gearmotor of 6000 rpm through 30:1 turns the wheel at 200 rpm = 20.9 rad/s
# (2.1 m/s at the 0.1 m rim).
name: differential_offset
description: differential drive with its axle 0.15 m behind the body origin, fixed wheels
body: {length: 0.6, width: 0.45}
wheels:
  - {name: left,  type: fixed, a: 0.1, dx: -0.15, dy: 0.2, max_speed: 20.9}
  - {name: right, type: fixed, a: 0.1, dx: -0.15, dy: -0.2, max_speed: 20.9}
