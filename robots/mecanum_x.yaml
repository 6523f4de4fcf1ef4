# A standard X-layout mecanum base with KUKA youBot dimensions (as used in Lynch & Park,
# Modern Robotics, ch. 13 and its capstone): wheel radius 0.0475 m, half wheelbase l = 0.235 m,
# half track w = 0.15 m. Seen from above the rollers in contact with the floor form an X
# pointing at the centre, so every wheel helps turning: the yaw column is +-(l + w)/a.
# In this model that is phi = -45 front-left, +45 front-right, +45 rear-left, -45 rear-right
# (checked against ros2_controllers' mecanum_drive_controller and WPILib's
# MecanumDriveKinematics: the inverse kinematics omega = (u -+ v -+ (l + w) r) / a).
# Wheel order (matrix rows, --omega): front_left, front_right, rear_left, rear_right (WPILib's).
# Units: metres, angles in degrees.
# Motor limits: the youBot's wheel drives are about 4,400 rpm motors through 26:1 gearboxes,
# about 169 rpm = 17.7 rad/s at the wheel (0.84 m/s at the rim; KUKA specifies 0.8 m/s for the
# base).
name: mecanum_x
description: standard X-layout mecanum, youBot dimensions (a = 0.0475 m, l = 0.235 m, w = 0.15 m)
body: {length: 0.58, width: 0.38}
wheels:
  - {name: front_left,  a: 0.0475, theta: 0, dx: 0.235,  dy: 0.15,  phi: -45, max_speed: 17.7}
  - {name: front_right, a: 0.0475, theta: 0, dx: 0.235,  dy: -0.15, phi: 45, max_speed: 17.7}
  - {name: rear_left,   a: 0.0475, theta: 0, dx: -0.235, dy: 0.15,  phi: 45, max_speed: 17.7}
  - {name: rear_right,  a: 0.0475, theta: 0, dx: -0.235, dy: -0.15, phi: -45, max_speed: 17.7}
