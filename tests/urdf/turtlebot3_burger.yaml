# TurtleBot3 Burger written by hand from ROBOTIS' published numbers (github.com/ROBOTIS-GIT/turtlebot3 at
# da785b7: turtlebot3_bringup/param/burger.yaml says wheels.separation 0.160, wheels.radius 0.033;
# turtlebot3_description/urdf/turtlebot3_burger.urdf puts the wheel axles at x = 0 of base_link).
# A differential drive of standard wheels; the castor is a skid pad (a fixed joint), not a wheel.
name: turtlebot3_burger
wheels:
  - {name: wheel_left_joint,  type: fixed, a: 0.033, dx: 0.0, dy: 0.08}
  - {name: wheel_right_joint, type: fixed, a: 0.033, dx: 0.0, dy: -0.08}
