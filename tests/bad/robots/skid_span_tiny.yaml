name: bad
skid: {y_left: 1e-300, y_right: 0}
wheels:
  - {name: fl, type: fixed, a: 0.1, dx: 0.2, dy: 0.25}
  - {name: rl, type: fixed, a: 0.1, dx: -0.2, dy: 0.25}
  - {name: rr, type: fixed, a: 0.1, dx: -0.2, dy: -0.25}
  - {name: fr, type: fixed, a: 0.1, dx: 0.2, dy: -0.25}
