<?xml version='1.0' encoding='utf-8'?>
<robot name="drawer">
  <link name="drawer_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="15.0"/>
      <inertia ixx="0.7065" ixy="0.0" ixz="0.0" iyy="1.412" iyz="0.0" izz="1.7945"/>
    </inertial>
    <visual>
      <geometry>
        <box size="1.03 0.66 0.02"/>
      </geometry>
      <origin xyz="-0.015 0.0 -0.17" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="1.03 0.66 0.02"/>
      </geometry>
      <origin xyz="-0.015 0.0 0.17" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="1.03 0.02 0.32"/>
      </geometry>
      <origin xyz="-0.015 0.32 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="1.03 0.02 0.32"/>
      </geometry>
      <origin xyz="-0.015 -0.32 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.02 0.62 0.32"/>
      </geometry>
      <origin xyz="-0.52 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="1.03 0.66 0.02"/>
      </geometry>
      <origin xyz="-0.015 0.0 -0.17" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="1.03 0.66 0.02"/>
      </geometry>
      <origin xyz="-0.015 0.0 0.17" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="1.03 0.02 0.32"/>
      </geometry>
      <origin xyz="-0.015 0.32 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="1.03 0.02 0.32"/>
      </geometry>
      <origin xyz="-0.015 -0.32 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.02 0.62 0.32"/>
      </geometry>
      <origin xyz="-0.52 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="drawer_drawer_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="5.0"/>
      <inertia ixx="0.1875" ixy="0.0" ixz="0.0" iyy="0.45416666666666666" iyz="0.0" izz="0.5666666666666665"/>
    </inertial>
    <visual>
      <geometry>
        <box size="1.0 0.6 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.13999999999999999" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.02 0.6 0.3"/>
      </geometry>
      <origin xyz="0.49 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.02 0.6 0.27999999999999997"/>
      </geometry>
      <origin xyz="-0.49 0.0 0.01" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.96 0.02 0.27999999999999997"/>
      </geometry>
      <origin xyz="0.0 0.29 0.01" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.96 0.02 0.27999999999999997"/>
      </geometry>
      <origin xyz="0.0 -0.29 0.01" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="1.0 0.6 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.13999999999999999" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.02 0.6 0.3"/>
      </geometry>
      <origin xyz="0.49 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.02 0.6 0.27999999999999997"/>
      </geometry>
      <origin xyz="-0.49 0.0 0.01" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.96 0.02 0.27999999999999997"/>
      </geometry>
      <origin xyz="0.0 0.29 0.01" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.96 0.02 0.27999999999999997"/>
      </geometry>
      <origin xyz="0.0 -0.29 0.01" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="drawer_handle_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0006733333333333335" ixy="0.0" ixz="0.0" iyy="1.3333333333333335e-05" iyz="0.0" izz="0.0006733333333333335"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.02 0.2 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.06 0.02 0.02"/>
      </geometry>
      <origin xyz="-0.04 0.09 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.06 0.02 0.02"/>
      </geometry>
      <origin xyz="-0.04 -0.09 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.02 0.2 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.06 0.02 0.02"/>
      </geometry>
      <origin xyz="-0.04 0.09 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.06 0.02 0.02"/>
      </geometry>
      <origin xyz="-0.04 -0.09 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <joint name="drawer_base_drawer_joint" type="prismatic">
    <parent link="drawer_base_link"/>
    <child link="drawer_drawer_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="50.0" velocity="1.0" lower="-0.01" upper="0.8"/>
  </joint>
  <joint name="drawer_handle_joint" type="fixed">
    <parent link="drawer_drawer_link"/>
    <child link="drawer_handle_link"/>
    <origin xyz="0.57 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
