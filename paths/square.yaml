# A 2 m square with sharp (90 degree) corners, counter-clockwise, back to the start.
# Waypoints are [x, y, psi]: x, y in metres (ground frame), psi in DEGREES (the heading an
# omnidirectional robot is asked to keep: here it faces +x all the way round).
# A differential drive cuts the corners (pure pursuit); a car cannot make them at all
# (its minimum turning radius), and `wheelsim follow` says so.
- [0, 0, 0]
- [2, 0, 0]
- [2, 2, 0]
- [0, 2, 0]
- [0, 0, 0]
