# robots/mecanum_x.yaml off the shelf: every wheel's radius, position and roller angle within
# its tolerance (numbers are 1-sigma spreads: m, and degrees for phi), 2048-tick encoders
# with half a tick of noise, and slipping rollers (k, m^2 per m travelled).
#   wheelsim drift robots/mecanum_x.yaml --errors errors/mecanum_x.yaml --twist 0,0.3,0 --duration 10 --runs 5000
seed: 3
wheels:
  all: {a: 0.0002, dx: 0.001, dy: 0.001, phi: 0.5}
encoders: {ticks_per_rev: 2048, noise: 0.5}
slip: {k: 1.0e-4}
