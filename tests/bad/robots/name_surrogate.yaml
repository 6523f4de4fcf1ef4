name: "\ud800"
wheels:
  - {name: w, a: 0.1, dx: 0, dy: 0}
