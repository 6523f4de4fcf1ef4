<?xml version="1.0"?>
<!-- A mecanum base with the KUKA youBot's published dimensions, as Lynch & Park, Modern Robotics (2017),
     ch. 13.2 and its capstone give them: wheel radius r = 0.0475 m, half wheelbase l = 0.235 m, half
     track w = 0.15 m (the hand-written robots/mecanum_x.yaml has the same numbers). The link structure
     is this test's, chosen to exercise chains of fixed joints: the root is base_footprint; base_link is
     fixed 0.0475 m above it; the front wheels hang from base_link, the rear ones from a fixed rear_axle
     link at x = -0.235 turned by yaw pi, so their joint origins and axes are written in a turned frame.
     Joint order front_left, front_right, rear_left, rear_right (robots/mecanum_x.yaml's). Wheels are
     spheres of the wheel radius (collision), except front_right, which has only a visual cylinder. -->
<robot name="youbot_base">
  <link name="base_footprint"/>
  <link name="base_link"/>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.0475" rpy="0 0 0"/>
  </joint>
  <link name="rear_axle"/>
  <joint name="rear_axle_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_axle"/>
    <origin xyz="-0.235 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <joint name="front_left" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_fl"/>
    <origin xyz="0.235 0.15 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="wheel_fl"><collision><geometry><sphere radius="0.0475"/></geometry></collision></link>
  <joint name="front_right" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_fr"/>
    <origin xyz="0.235 -0.15 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_fr"><visual><geometry><cylinder radius="0.0475" length="0.03"/></geometry></visual></link>
  <joint name="rear_left" type="continuous">
    <parent link="rear_axle"/>
    <child link="wheel_rl"/>
    <origin xyz="0 -0.15 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <link name="wheel_rl"><collision><geometry><sphere radius="0.0475"/></geometry></collision></link>
  <joint name="rear_right" type="continuous">
    <parent link="rear_axle"/>
    <child link="wheel_rr"/>
    <origin xyz="0 0.15 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <link name="wheel_rr"><collision><geometry><sphere radius="0.0475"/></geometry></collision></link>
</robot>
