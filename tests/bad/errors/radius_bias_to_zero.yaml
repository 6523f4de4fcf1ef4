# every radius biased to zero or below: the draw cannot be a wheel
seed: 1
wheels:
  all: {a: {bias: -0.3}}
