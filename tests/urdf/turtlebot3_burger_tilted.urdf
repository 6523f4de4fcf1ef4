<?xml version="1.0" ?>
<!-- A broken URDF for the README and tests/test_urdf_import.py: turtlebot3_burger.urdf (beside this file)
     with wheel_left_joint's axis tilted 45 degrees out of the horizontal, (0, 0, 1) -> (0, 0.7, 0.7) in
     the wheel link, which its rpy (-1.57, 0, 0) turns to about (0, 0.7, -0.7) in base_link.
     `wheelsim import` must warn that the joint is not a wheel, not drop it silently. --><!-- TurtleBot3 Burger, from ROBOTIS' published description: github.com/ROBOTIS-GIT/turtlebot3 at commit
     da785b7201d317e6e2a662e41bb3d3fd50ebd503, turtlebot3_description/urdf/turtlebot3_burger.urdf, with its
     xacro namespace argument expanded to "" and materials, inertials and meshes left out. Every number below
     is that file's:
       base_joint origin 0 0 0.010; base_link collision box 0.140 x 0.140 x 0.143 at (-0.032, 0, 0.070);
       wheel joints at (0, +-0.080, 0.023), rpy (-1.57, 0, 0), axis (0, 0, 1); wheel collision cylinders
       radius 0.033, length 0.018; caster_back_joint (fixed) at (-0.081, 0, -0.004) with a box.
     The wheel radius 0.033 m and separation 0.160 m agree with turtlebot3_bringup/param/burger.yaml. -->
<robot name="turtlebot3_burger">
  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0.0 0.0 0.010" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <collision>
      <origin xyz="-0.032 0 0.070" rpy="0 0 0"/>
      <geometry><box size="0.140 0.140 0.143"/></geometry>
    </collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left_link"/>
    <origin xyz="0.0 0.08 0.023" rpy="-1.57 0 0"/>
    <axis xyz="0 0.7 0.7"/>
  </joint>
  <link name="wheel_left_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.018" radius="0.033"/></geometry>
    </collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right_link"/>
    <origin xyz="0.0 -0.080 0.023" rpy="-1.57 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wheel_right_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.018" radius="0.033"/></geometry>
    </collision>
  </link>
  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.081 0 -0.004" rpy="-1.57 0 0"/>
  </joint>
  <link name="caster_back_link">
    <collision>
      <origin xyz="0 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.030 0.009 0.020"/></geometry>
    </collision>
  </link>
  <joint name="scan_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_scan"/>
    <origin xyz="-0.032 0 0.172" rpy="0 0 0"/>
  </joint>
  <link name="base_scan">
    <collision>
      <origin xyz="0.015 0 -0.0065" rpy="0 0 0"/>
      <geometry><cylinder length="0.0315" radius="0.055"/></geometry>
    </collision>
  </link>
</robot>
