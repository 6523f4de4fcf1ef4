# robots/differential.yaml: a 4 m square, counter-clockwise: 10 s at 0.4 m/s, then a
# quarter turn in place in 4 s (pi/8 rad/s), four times.
#   wheelsim drift robots/differential.yaml --errors errors/differential_radius.yaml --schedule schedules/differential_square.yaml
segments:
  - {duration: 10, twist: [0.4, 0, 0]}
  - {duration: 4, twist: [0, 0, 0.39269908169872414]}
  - {duration: 10, twist: [0.4, 0, 0]}
  - {duration: 4, twist: [0, 0, 0.39269908169872414]}
  - {duration: 10, twist: [0.4, 0, 0]}
  - {duration: 4, twist: [0, 0, 0.39269908169872414]}
  - {duration: 10, twist: [0.4, 0, 0]}
  - {duration: 4, twist: [0, 0, 0.39269908169872414]}
