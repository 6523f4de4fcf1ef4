# Clearpath Husky written by hand from Clearpath's published numbers (github.com/husky/husky at dff7c81,
# husky_description/urdf/husky.urdf.xacro): wheelbase 0.5120 m, track 0.5708 m, wheel radius 0.1651 m,
# the wheels at (+-wheelbase/2, +-track/2) of base_link. A four-wheel skid-steer of standard wheels.
# (husky_control/config/control.yaml sets wheel_separation_multiplier 1.875, a measured skid model the
# URDF does not carry.) Wheel order as the URDF's joints.
name: husky
wheels:
  - {name: front_left_wheel,  type: fixed, a: 0.1651, dx: 0.256,  dy: 0.2854}
  - {name: front_right_wheel, type: fixed, a: 0.1651, dx: 0.256,  dy: -0.2854}
  - {name: rear_left_wheel,   type: fixed, a: 0.1651, dx: -0.256, dy: 0.2854}
  - {name: rear_right_wheel,  type: fixed, a: 0.1651, dx: -0.256, dy: -0.2854}
