<?xml version='1.0' encoding='utf-8'?>
<robot name="table">
  <link name="table_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.78" rpy="0.0 0.0 0.0"/>
      <mass value="20.0"/>
      <inertia ixx="4.269333333333334" ixy="0.0" ixz="0.0" iyy="15.002666666666665" iyz="0.0" izz="19.26666666666667"/>
    </inertial>
    <visual>
      <geometry>
        <box size="3.0 1.6 0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.78" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.5_0.35_0.25_1">
        <color rgba="0.5 0.35 0.25 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="-1.45 -0.75 0.38" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.5_0.35_0.25_1">
        <color rgba="0.5 0.35 0.25 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="-1.45 0.75 0.38" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.5_0.35_0.25_1">
        <color rgba="0.5 0.35 0.25 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="1.45 -0.75 0.38" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.5_0.35_0.25_1">
        <color rgba="0.5 0.35 0.25 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="1.45 0.75 0.38" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.5_0.35_0.25_1">
        <color rgba="0.5 0.35 0.25 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="3.0 1.6 0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.78" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="-1.45 -0.75 0.38" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="-1.45 0.75 0.38" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="1.45 -0.75 0.38" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.1 0.1 0.76"/>
      </geometry>
      <origin xyz="1.45 0.75 0.38" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
</robot>
