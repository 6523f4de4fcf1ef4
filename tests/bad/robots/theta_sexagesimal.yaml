name: bad
wheels:
  - {name: w0, a: 0.05, theta: 0, dx: 0.3, dy: 0.2, phi: 45}
  - {name: w1, a: 0.05, theta: 0, dx: -0.3, dy: 0.2, phi: -45}
  - {name: w2, a: 0.05, theta: 1:30, dx: -0.3, dy: -0.2, phi: 45}
  - {name: w3, a: 0.05, theta: 0, dx: 0.3, dy: -0.2, phi: -45}
