# The real robot behind errors/differential_radius.yaml: robots/differential.yaml with its left
# wheel 0.5 % larger. A run of it stands in for a motion-capture log in the README's
# walk-through (its CSV has wheel speeds and the true x, y, psi).
name: differential_as_built
description: robots/differential.yaml as built, left wheel 0.3015 m
body: {length: 0.6, width: 0.4}
wheels:
  - {name: left,  a: 0.3015, theta: 0, dx: 0.0, dy: 0.2, phi: 0}
  - {name: right, a: 0.3,    theta: 0, dx: 0.0, dy: -0.2, phi: 0}
