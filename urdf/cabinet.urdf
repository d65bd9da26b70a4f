<?xml version='1.0' encoding='utf-8'?>
<robot name="cabinet">
  <link name="cabinet_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="cabinet_body_link">
    <inertial>
      <origin xyz="0.0 0.0 0.95" rpy="0.0 0.0 0.0"/>
      <mass value="30.0"/>
      <inertia ixx="15.424999999999999" ixy="0.0" ixz="0.0" iyy="10.625" iyz="0.0" izz="8.000000000000002"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.8 1.6 0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.04" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.8 1.6 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 1.89" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.02 1.6 1.7999999999999998"/>
      </geometry>
      <origin xyz="0.39 0.0 0.98" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.78 0.02 1.7999999999999998"/>
      </geometry>
      <origin xyz="-0.01 0.79 0.98" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.78 0.02 1.7999999999999998"/>
      </geometry>
      <origin xyz="-0.01 -0.79 0.98" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.8 1.6 0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.04" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.8 1.6 0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 1.89" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.02 1.6 1.7999999999999998"/>
      </geometry>
      <origin xyz="0.39 0.0 0.98" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.78 0.02 1.7999999999999998"/>
      </geometry>
      <origin xyz="-0.01 0.79 0.98" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.78 0.02 1.7999999999999998"/>
      </geometry>
      <origin xyz="-0.01 -0.79 0.98" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="cabinet_shelf_link">
    <inertial>
      <origin xyz="0.0 0.0 0.95" rpy="0.0 0.0 0.0"/>
      <mass value="6.0"/>
      <inertia ixx="1.4050000000000002" ixy="0.0" ixz="0.0" iyy="0.44500000000000006" iyz="0.0" izz="1.6000000000000003"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.76 1.56 0.02"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.5299999999999999" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.76 1.56 0.02"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.9799999999999999" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.76 1.56 0.02"/>
      </geometry>
      <origin xyz="-0.01 0.0 1.43" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.45_0.3_1">
        <color rgba="0.6 0.45 0.3 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.76 1.56 0.02"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.5299999999999999" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.76 1.56 0.02"/>
      </geometry>
      <origin xyz="-0.01 0.0 0.9799999999999999" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.76 1.56 0.02"/>
      </geometry>
      <origin xyz="-0.01 0.0 1.43" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="cabinet_door_link">
    <inertial>
      <origin xyz="-0.01 -0.8 0.04" rpy="0.0 0.0 0.0"/>
      <mass value="8.0"/>
      <inertia ixx="3.9149333333333334" ixy="0.0" ixz="0.0" iyy="2.208533333333333" iyz="0.0" izz="1.7069333333333336"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.02 1.6 1.8199999999999998"/>
      </geometry>
      <origin xyz="-0.01 -0.8 0.04" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.75_0.6_0.45_1">
        <color rgba="0.75 0.6 0.45 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.02 1.6 1.8199999999999998"/>
      </geometry>
      <origin xyz="-0.01 -0.8 0.04" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="cabinet_knob_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.05"/>
      <inertia ixx="8.333333333333336e-05" ixy="0.0" ixz="0.0" iyy="8.333333333333336e-05" iyz="0.0" izz="8.333333333333336e-05"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.03 0.015 0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <box size="0.03 0.015 0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.13" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.03 0.015 0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <box size="0.03 0.015 0.01"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.13" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="cabinet_handle_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00016520833333333337" ixy="0.0" ixz="0.0" iyy="0.0001641666666666667" iyz="0.0" izz="2.708333333333333e-06"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.01 0.015 0.14"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.8_0.8_0.85_1">
        <color rgba="0.8 0.8 0.85 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.01 0.015 0.14"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <joint name="cabinet_body_joint" type="fixed">
    <parent link="cabinet_base_link"/>
    <child link="cabinet_body_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="cabinet_shelf_joint" type="fixed">
    <parent link="cabinet_body_link"/>
    <child link="cabinet_shelf_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="cabinet_cabinet_door_joint" type="revolute">
    <parent link="cabinet_body_link"/>
    <child link="cabinet_door_link"/>
    <origin xyz="-0.4 0.8 0.95" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="50.0" velocity="5.0" lower="-1.5707963267948966" upper="0.0"/>
  </joint>
  <joint name="cabinet_knob_joint" type="fixed">
    <parent link="cabinet_door_link"/>
    <child link="cabinet_knob_link"/>
    <origin xyz="-0.035 -1.5 0.065" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="cabinet_handle_joint" type="fixed">
    <parent link="cabinet_knob_link"/>
    <child link="cabinet_handle_link"/>
    <origin xyz="-0.02 0.0 -0.065" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
