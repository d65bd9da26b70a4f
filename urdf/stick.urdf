<?xml version='1.0' encoding='utf-8'?>
<robot name="stick">
  <link name="stick_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="stick_stick_link">
    <inertial>
      <origin xyz="0.0 -0.25 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.5"/>
      <inertia ixx="0.010833333333333334" ixy="0.0" ixz="0.0" iyy="0.0008333333333333335" iyz="0.0" izz="0.010833333333333334"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.1 0.5 0.1"/>
      </geometry>
      <origin xyz="0.0 -0.25 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.5_0.35_0.25_1">
        <color rgba="0.5 0.35 0.25 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.1 0.5 0.1"/>
      </geometry>
      <origin xyz="0.0 -0.25 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <joint name="stick_stick_joint" type="fixed">
    <parent link="stick_base_link"/>
    <child link="stick_stick_link"/>
    <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
