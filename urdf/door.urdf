<?xml version='1.0' encoding='utf-8'?>
<robot name="door">
  <link name="door_base_link">
    <inertial>
      <origin xyz="0.0 0.0 1.03" rpy="0.0 0.0 0.0"/>
      <mass value="100.0"/>
      <inertia ixx="134.55083333333332" ixy="0.0" ixz="0.0" iyy="35.446666666666665" iyz="0.0" izz="99.27083333333331"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.1 0.15 2.06"/>
      </geometry>
      <origin xyz="0.0 0.725 1.03" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.85_0.85_0.8_1">
        <color rgba="0.85 0.85 0.8 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 1.0 2.36"/>
      </geometry>
      <origin xyz="0.0 1.3 1.18" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.85_0.85_0.8_1">
        <color rgba="0.85 0.85 0.8 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 1.0 2.36"/>
      </geometry>
      <origin xyz="0.0 -1.15 1.18" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.85_0.85_0.8_1">
        <color rgba="0.85 0.85 0.8 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 1.45 0.3"/>
      </geometry>
      <origin xyz="0.0 0.075 2.21" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.85_0.85_0.8_1">
        <color rgba="0.85 0.85 0.8 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.1 0.15 2.06"/>
      </geometry>
      <origin xyz="0.0 0.725 1.03" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 1.0 2.36"/>
      </geometry>
      <origin xyz="0.0 1.3 1.18" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 1.0 2.36"/>
      </geometry>
      <origin xyz="0.0 -1.15 1.18" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 1.45 0.3"/>
      </geometry>
      <origin xyz="0.0 0.075 2.21" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="door_door_link">
    <inertial>
      <origin xyz="0.0 -0.65 1.03" rpy="0.0 0.0 0.0"/>
      <mass value="20.0"/>
      <inertia ixx="9.889333333333333" ixy="0.0" ixz="0.0" iyy="7.076833333333333" iyz="0.0" izz="2.8208333333333333"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.05 1.29 2.0500000000000003"/>
      </geometry>
      <origin xyz="0.0 -0.65 1.03" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.05 1.29 2.0500000000000003"/>
      </geometry>
      <origin xyz="0.0 -0.65 1.03" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="door_handle_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00026267500000000003" ixy="0.0" ixz="0.0" iyy="0.00026267500000000003" iyz="0.0" izz="2.5349999999999996e-05"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.013" length="0.1"/>
      </geometry>
      <origin xyz="0.0 0.05 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <cylinder radius="0.01" length="0.1"/>
      </geometry>
      <origin xyz="0.05 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.013" length="0.1"/>
      </geometry>
      <origin xyz="0.0 0.05 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <cylinder radius="0.01" length="0.1"/>
      </geometry>
      <origin xyz="0.05 0.0 0.0" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <joint name="door_door_joint" type="revolute">
    <parent link="door_base_link"/>
    <child link="door_door_link"/>
    <origin xyz="0.0 0.65 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="1.0" lower="-1.5707963267948966" upper="1.5707963267948966"/>
    <dynamics damping="100.0"/>
  </joint>
  <joint name="door_handle_joint" type="fixed">
    <parent link="door_door_link"/>
    <child link="door_handle_link"/>
    <origin xyz="-0.125 -1.22 0.95" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
