name: bad
wheels:
  - {name: fl, type: steered, a: 0.1, dx: 0.3, dy: 0.2}
  - {name: steer_fl, type: fixed, a: 0.1, dx: -0.3, dy: 0.2}
  - {name: rr, type: fixed, a: 0.1, dx: -0.3, dy: -0.2}
