# robots/differential.yaml as built: its left wheel is 0.5 % larger than the file says
# (0.3015 m, not 0.3), its encoders have 4096 ticks per revolution, and its wheels slip a
# little (Siegwart's k: each wheel's travel has variance k per metre travelled).
#   wheelsim umbmark robots/differential.yaml --errors errors/differential_radius.yaml --side 4
seed: 1
wheels:
  left: {a: {bias: 0.0015}}
encoders: {ticks_per_rev: 4096}
slip: {k: 1.0e-6}
