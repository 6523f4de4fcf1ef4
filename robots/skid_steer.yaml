# A four-wheel skid-steer in the seed's model: plain wheels as roller wheels with phi = 0,
# which lets each wheel slide sideways for free (the seed's assumption). Left wheels and right
# wheels each act like one wheel of a differential drive; front and rear speeds that differ
# on one side fight, and the run reports that slip. (A real skid-steer skids when it turns;
# that model, with wheels that cannot slide, is issue 6's `type: fixed`.)
# Wheelbase 0.4 m, track 0.5 m, wheel radius 0.1 m.
# Wheel order (matrix rows, --omega): front_left, rear_left, rear_right, front_right.
# Units: metres, angles in degrees.
# Motor limits: a 12 V gearmotor of 6000 rpm through 30:1 turns the wheel at 200 rpm = 20.9 rad/s
# (2.1 m/s at the 0.1 m rim).
name: skid_steer
description: four-wheel skid-steer in the seed's model (phi = 0 wheels slide sideways freely)
body: {length: 0.6, width: 0.5}
wheels:
  - {name: front_left,  a: 0.1, dx: 0.2,  dy: 0.25,  phi: 0, max_speed: 20.9}
  - {name: rear_left,   a: 0.1, dx: -0.2, dy: 0.25,  phi: 0, max_speed: 20.9}
  - {name: rear_right,  a: 0.1, dx: -0.2, dy: -0.25, phi: 0, max_speed: 20.9}
  - {name: front_right, a: 0.1, dx: 0.2,  dy: -0.25, phi: 0, max_speed: 20.9}
