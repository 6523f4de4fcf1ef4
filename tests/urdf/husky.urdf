<?xml version="1.0"?>
<!-- Clearpath Husky, from Clearpath's published description: github.com/husky/husky at commit
     dff7c81a277e916d6169f118ab33809b429d0acf (0.6.10), husky_description/urdf/husky.urdf.xacro and
     wheel.urdf.xacro, expanded by hand with the default bumper extensions (0) and without accessories,
     meshes, inertials and gazebo tags. Its properties: wheelbase 0.5120, track 0.5708,
     wheel_vertical_offset 0.03282, wheel_length 0.1143, wheel_radius 0.1651, base_x_size 0.98740000,
     base_y_size 0.57090000, base_z_size 0.24750000, M_PI 3.14159. So: wheel joints at
     (+-wheelbase/2, +-track/2, wheel_vertical_offset) = (+-0.256, +-0.2854, 0.03282), axis (0, 1, 0);
     wheel collision cylinders rpy (M_PI/2, 0, 0) = (1.570795, 0, 0); base_footprint_joint z =
     wheel_vertical_offset - wheel_radius = -0.13228; base collision box
     0.9874 x 0.5709 x 0.12375 at z = base_z_size/4 = 0.061875. -->
<robot name="husky">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.061875" rpy="0 0 0"/>
      <geometry><box size="0.9874 0.5709 0.12375"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.175625" rpy="0 0 0"/>
      <geometry><box size="0.78992 0.5709 0.10375"/></geometry>
    </collision>
  </link>
  <link name="base_footprint"/>
  <joint name="base_footprint_joint" type="fixed">
    <origin xyz="0 0 -0.13228" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="base_footprint"/>
  </joint>
  <link name="inertial_link"/>
  <joint name="inertial_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="inertial_link"/>
  </joint>
  <link name="front_left_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.570795 0 0"/>
      <geometry><cylinder length="0.1143" radius="0.1651"/></geometry>
    </collision>
  </link>
  <joint name="front_left_wheel" type="continuous">
    <parent link="base_link"/>
    <child link="front_left_wheel_link"/>
    <origin xyz="0.256 0.2854 0.03282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="front_right_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.570795 0 0"/>
      <geometry><cylinder length="0.1143" radius="0.1651"/></geometry>
    </collision>
  </link>
  <joint name="front_right_wheel" type="continuous">
    <parent link="base_link"/>
    <child link="front_right_wheel_link"/>
    <origin xyz="0.256 -0.2854 0.03282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="rear_left_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.570795 0 0"/>
      <geometry><cylinder length="0.1143" radius="0.1651"/></geometry>
    </collision>
  </link>
  <joint name="rear_left_wheel" type="continuous">
    <parent link="base_link"/>
    <child link="rear_left_wheel_link"/>
    <origin xyz="-0.256 0.2854 0.03282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="rear_right_wheel_link">
    <collision>
      <origin xyz="0 0 0" rpy="1.570795 0 0"/>
      <geometry><cylinder length="0.1143" radius="0.1651"/></geometry>
    </collision>
  </link>
  <joint name="rear_right_wheel" type="continuous">
    <parent link="base_link"/>
    <child link="rear_right_wheel_link"/>
    <origin xyz="-0.256 -0.2854 0.03282" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
