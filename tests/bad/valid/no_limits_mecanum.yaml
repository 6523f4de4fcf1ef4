# The seed's mecanum without motor limits (robots/mecanum.yaml clips wheel speeds to its
# max_speed, so a run of 1e308 rad/s there is clipped, not overflowed): the overflow case
# of the broken-input corpus needs wheel speeds that reach the integrator unchanged.
name: mecanum
wheels:
  - {name: front_left,  a: 0.3, dx: 0.3,  dy: 0.2,  phi: 45}
  - {name: rear_left,   a: 0.3, dx: -0.3, dy: 0.2,  phi: -45}
  - {name: rear_right,  a: 0.3, dx: -0.3, dy: -0.2, phi: 45}
  - {name: front_right, a: 0.3, dx: 0.3,  dy: -0.2, phi: -45}
