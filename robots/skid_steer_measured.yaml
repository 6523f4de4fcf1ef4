# The skid-steer of skid_steer_fixed.yaml with a measured model of its turning: real skid-steers
# are tuned by measurement, so the twist comes from an effective track (ros2_controllers'
# wheel_separation_multiplier; Mandow et al. 2007 for the ICR form) instead of least squares:
#   u = a (w_left + w_right) / 2,   r = a (w_right - w_left) / (track_factor * track)
# The wheels still cannot slide, so each run reports how much they skid.
# track_factor 1.64 = (d^2 + l^2) / d^2 is what least squares implies for this layout; a
# measured value replaces it. Wheel order: front_left, rear_left, rear_right, front_right.
# Units: metres, degrees.
# Motor limits: a 12 V gearmotor of 6000 rpm through 30:1 turns the wheel at 200 rpm = 20.9 rad/s
# (2.1 m/s at the 0.1 m rim).
name: skid_steer_measured
description: four-wheel skid-steer (fixed wheels) with a measured effective track, factor 1.64
body: {length: 0.6, width: 0.5}
skid: {track_factor: 1.64}
wheels:
  - {name: front_left,  type: fixed, a: 0.1, dx: 0.2,  dy: 0.25, max_speed: 20.9}
  - {name: rear_left,   type: fixed, a: 0.1, dx: -0.2, dy: 0.25, max_speed: 20.9}
  - {name: rear_right,  type: fixed, a: 0.1, dx: -0.2, dy: -0.25, max_speed: 20.9}
  - {name: front_right, type: fixed, a: 0.1, dx: 0.2,  dy: -0.25, max_speed: 20.9}
