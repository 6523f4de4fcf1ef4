# The seed's two-wheel differential drive (chapter 3, eq. 3.1-3.4, Figure 16).
# Two plain wheels on one axle through the body origin, wheel spacing 2d = 0.4 m across.
# The seed models them as roller wheels with phi = 0 (free to slide sideways), which is exact
# for an axle through the origin: v is simply lost (rank 2), never forbidden.
# Units: metres, angles in degrees. Wheel order (matrix rows, --omega): left, right.
#   W = [[a/2, a/2], [0, 0], [-a/(2d), a/(2d)]]   (eq. 3.4), a = 0.3, d = 0.2
# Motor limits (DESIGN.md section 13): a motor rated 3000 rpm through a 50:1 gearbox turns the
# wheel at 60 rpm = 2 pi rad/s, so max_speed 6.28 rad/s (1.88 m/s at the 0.3 m rim).
name: differential
description: the seed's two-wheel differential drive (chapter 3), a = 0.3 m, track 0.4 m
body: {length: 0.6, width: 0.4}
wheels:
  - {name: left,  a: 0.3, theta: 0, dx: 0.0, dy: 0.2, phi: 0, max_speed: 6.28}
  - {name: right, a: 0.3, theta: 0, dx: 0.0, dy: -0.2, phi: 0, max_speed: 6.28}
