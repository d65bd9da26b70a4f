<?xml version='1.0' encoding='utf-8'?>
<robot name="cube">
  <link name="cube_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="cube_cube_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00021333333333333336" ixy="0.0" ixz="0.0" iyy="0.00021333333333333336" iyz="0.0" izz="0.00021333333333333336"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.08 0.08 0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.85_0.2_0.2_1">
        <color rgba="0.85 0.2 0.2 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.08 0.08 0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <joint name="cube_cube_joint" type="fixed">
    <parent link="cube_base_link"/>
    <child link="cube_cube_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
