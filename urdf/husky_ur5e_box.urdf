<?xml version='1.0' encoding='utf-8'?>
<robot name="husky_ur5e">
  <link name="base_footprint">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.04" rpy="0.0 0.0 0.0"/>
      <mass value="46.0"/>
      <inertia ixx="1.4842017299999999" ixy="0.0" ixz="0.0" iyy="3.972157538333333" iyz="0.0" izz="4.986728018333334"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.9874 0.5709 0.2475"/>
      </geometry>
      <origin xyz="0.0 0.0 0.04375" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.95_0.75_0.1_1">
        <color rgba="0.95 0.75 0.1 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.9874 0.6850999999999999 0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.05" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="front_left_wheel_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="2.637"/>
      <inertia ixx="0.020840764770000002" ixy="0.0" ixz="0.0" iyy="0.020840764770000002" iyz="0.0" izz="0.035939686185"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="rgba_0.15_0.15_0.15_1">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="front_right_wheel_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="2.637"/>
      <inertia ixx="0.020840764770000002" ixy="0.0" ixz="0.0" iyy="0.020840764770000002" iyz="0.0" izz="0.035939686185"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="rgba_0.15_0.15_0.15_1">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="rear_left_wheel_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="2.637"/>
      <inertia ixx="0.020840764770000002" ixy="0.0" ixz="0.0" iyy="0.020840764770000002" iyz="0.0" izz="0.035939686185"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="rgba_0.15_0.15_0.15_1">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="rear_right_wheel_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="2.637"/>
      <inertia ixx="0.020840764770000002" ixy="0.0" ixz="0.0" iyy="0.020840764770000002" iyz="0.0" izz="0.035939686185"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="rgba_0.15_0.15_0.15_1">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="top_plate_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001666666666666667" ixy="0.0" ixz="0.0" iyy="0.001666666666666667" iyz="0.0" izz="0.001666666666666667"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.8 0.5 0.0063"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.003" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.15_0.15_0.15_1">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="ur_arm_base_link">
    <inertial>
      <origin xyz="0.0 0.0 0.03" rpy="0.0 0.0 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.008324999999999999" ixy="0.0" ixz="0.0" iyy="0.008324999999999999" iyz="0.0" izz="0.01125"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.075" length="0.09"/>
      </geometry>
      <origin xyz="0.0 0.0 0.045" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.3_0.5_0.8_1">
        <color rgba="0.3 0.5 0.8 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.075" length="0.09"/>
      </geometry>
      <origin xyz="0.0 0.0 0.045" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_base">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="ur_arm_shoulder_link">
    <inertial>
      <origin xyz="0.0 0.0 0.14" rpy="0.0 0.0 0.0"/>
      <mass value="3.761"/>
      <inertia ixx="0.005923575" ixy="0.0" ixz="0.0" iyy="0.005923575" iyz="0.0" izz="0.006769799999999999"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.06" length="0.09"/>
      </geometry>
      <origin xyz="0.0 0.0 0.14" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.3_0.5_0.8_1">
        <color rgba="0.3 0.5 0.8 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.06" length="0.09"/>
      </geometry>
      <origin xyz="0.0 0.0 0.14" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0.0 0.138" rpy="0.0 0.0 0.0"/>
      <mass value="8.058"/>
      <inertia ixx="0.07816260000000001" ixy="0.0" ixz="0.0" iyy="0.07816260000000001" iyz="0.0" izz="0.010072500000000002"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
      <origin xyz="0.0 0.0 0.07" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.6_0.6_1">
        <color rgba="0.6 0.6 0.6 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <cylinder radius="0.05" length="0.33"/>
      </geometry>
      <origin xyz="-0.2125 0.0 0.138" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="rgba_0.6_0.6_0.6_1">
        <color rgba="0.6 0.6 0.6 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
      <origin xyz="0.0 0.0 0.07" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <cylinder radius="0.05" length="0.33"/>
      </geometry>
      <origin xyz="-0.2125 0.0 0.138" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_forearm_link">
    <inertial>
      <origin xyz="-0.196 0.0 0.007" rpy="0.0 0.0 0.0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0224834" ixy="0.0" ixz="0.0" iyy="0.0224834" iyz="0.0" izz="0.0022768000000000003"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.05" length="0.12"/>
      </geometry>
      <origin xyz="0.0 0.0 0.07" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.3_0.5_0.8_1">
        <color rgba="0.3 0.5 0.8 1.0"/>
      </material>
    </visual>
    <visual>
      <geometry>
        <cylinder radius="0.04" length="0.3"/>
      </geometry>
      <origin xyz="-0.196 0.0 0.007" rpy="-0.0 1.5707963267948966 0.0"/>
      <material name="rgba_0.3_0.5_0.8_1">
        <color rgba="0.3 0.5 0.8 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.05" length="0.12"/>
      </geometry>
      <origin xyz="0.0 0.0 0.07" rpy="0.0 0.0 0.0"/>
    </collision>
    <collision>
      <geometry>
        <cylinder radius="0.04" length="0.3"/>
      </geometry>
      <origin xyz="-0.196 0.0 0.007" rpy="-0.0 1.5707963267948966 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_wrist_1_link">
    <inertial>
      <origin xyz="0.0 0.0 0.1133" rpy="0.0 0.0 0.0"/>
      <mass value="1.37"/>
      <inertia ixx="0.0014727499999999999" ixy="0.0" ixz="0.0" iyy="0.0014727499999999999" iyz="0.0" izz="0.0010960000000000002"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.04" length="0.09"/>
      </geometry>
      <origin xyz="0.0 0.0 0.1133" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.6_0.6_1">
        <color rgba="0.6 0.6 0.6 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.04" length="0.09"/>
      </geometry>
      <origin xyz="0.0 0.0 0.1133" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_wrist_2_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0797" rpy="0.0 0.0 0.0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0012133333333333334" ixy="0.0" ixz="0.0" iyy="0.0012133333333333334" iyz="0.0" izz="0.0010400000000000001"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.04" length="0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0797" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.3_0.5_0.8_1">
        <color rgba="0.3 0.5 0.8 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.04" length="0.08"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0797" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_wrist_3_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0816" rpy="0.0 0.0 0.0"/>
      <mass value="0.365"/>
      <inertia ixx="0.000173375" ixy="0.0" ixz="0.0" iyy="0.000173375" iyz="0.0" izz="0.000292"/>
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.04" length="0.03"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0816" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.6_0.6_1">
        <color rgba="0.6 0.6 0.6 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <cylinder radius="0.04" length="0.03"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0816" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="ur_arm_flange">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="ur_arm_ee_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="gripper_base_link">
    <inertial>
      <origin xyz="0.03 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0029666666666666674" ixy="0.0" ixz="0.0" iyy="0.0003" iyz="0.0" izz="0.0029666666666666674"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.06 0.26 0.06"/>
      </geometry>
      <origin xyz="0.03 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.15_0.15_0.15_1">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.06 0.26 0.06"/>
      </geometry>
      <origin xyz="0.03 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="gripper_left_finger_link">
    <inertial>
      <origin xyz="0.075 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.05"/>
      <inertia ixx="3.2041666666666676e-06" ixy="0.0" ixz="0.0" iyy="9.635416666666667e-05" iyz="0.0" izz="9.434999999999999e-05"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.15 0.012 0.025"/>
      </geometry>
      <origin xyz="0.075 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.6_0.6_1">
        <color rgba="0.6 0.6 0.6 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.15 0.012 0.025"/>
      </geometry>
      <origin xyz="0.075 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="gripper_right_finger_link">
    <inertial>
      <origin xyz="0.075 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.05"/>
      <inertia ixx="3.2041666666666676e-06" ixy="0.0" ixz="0.0" iyy="9.635416666666667e-05" iyz="0.0" izz="9.434999999999999e-05"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.15 0.012 0.025"/>
      </geometry>
      <origin xyz="0.075 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="rgba_0.6_0.6_0.6_1">
        <color rgba="0.6 0.6 0.6 1.0"/>
      </material>
    </visual>
    <collision>
      <geometry>
        <box size="0.15 0.012 0.025"/>
      </geometry>
      <origin xyz="0.075 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="gripper_tcp_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0.0" ixz="0.0" iyy="1e-06" iyz="0.0" izz="1e-06"/>
    </inertial>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0.0 0.0 0.13" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="front_left_wheel_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_left_wheel_link"/>
    <origin xyz="0.256 0.2854 0.03282" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="front_right_wheel_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_right_wheel_link"/>
    <origin xyz="0.256 -0.2854 0.03282" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="rear_left_wheel_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_left_wheel_link"/>
    <origin xyz="-0.256 0.2854 0.03282" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="rear_right_wheel_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_right_wheel_link"/>
    <origin xyz="-0.256 -0.2854 0.03282" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="top_plate_joint" type="fixed">
    <parent link="base_link"/>
    <child link="top_plate_link"/>
    <origin xyz="0.0812 0.0 0.225" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="top_plate_link"/>
    <child link="ur_arm_base_link"/>
    <origin xyz="-0.08122 0.0 0.0" rpy="0.0 0.0 3.141592653589793"/>
  </joint>
  <joint name="ur_arm_base_link_base_fixed_joint" type="fixed">
    <parent link="ur_arm_base_link"/>
    <child link="ur_arm_base"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 -3.141592653589793"/>
  </joint>
  <joint name="ur_arm_shoulder_pan_joint" type="revolute">
    <parent link="ur_arm_base"/>
    <child link="ur_arm_shoulder_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="150.0" velocity="3.14" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="ur_arm_shoulder_lift_joint" type="revolute">
    <parent link="ur_arm_shoulder_link"/>
    <child link="ur_arm_upper_arm_link"/>
    <origin xyz="0.0 0.0 0.1625" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="150.0" velocity="3.14" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="ur_arm_elbow_joint" type="revolute">
    <parent link="ur_arm_upper_arm_link"/>
    <child link="ur_arm_forearm_link"/>
    <origin xyz="-0.425 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="150.0" velocity="3.14" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="ur_arm_wrist_1_joint" type="revolute">
    <parent link="ur_arm_forearm_link"/>
    <child link="ur_arm_wrist_1_link"/>
    <origin xyz="-0.3922 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="28.0" velocity="6.28" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="ur_arm_wrist_2_joint" type="revolute">
    <parent link="ur_arm_wrist_1_link"/>
    <child link="ur_arm_wrist_2_link"/>
    <origin xyz="0.0 0.0 0.1333" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="28.0" velocity="6.28" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="ur_arm_wrist_3_joint" type="revolute">
    <parent link="ur_arm_wrist_2_link"/>
    <child link="ur_arm_wrist_3_link"/>
    <origin xyz="0.0 0.0 0.0997" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="28.0" velocity="6.28" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="ur_arm_flange_fixed_joint" type="fixed">
    <parent link="ur_arm_wrist_3_link"/>
    <child link="ur_arm_flange"/>
    <origin xyz="0.0 0.0 0.0996" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="ur_arm_ee_fixed_joint" type="fixed">
    <parent link="ur_arm_flange"/>
    <child link="ur_arm_ee_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -1.5707963267948966 0.0"/>
  </joint>
  <joint name="gripper_base_joint" type="fixed">
    <parent link="ur_arm_ee_link"/>
    <child link="gripper_base_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="gripper_tcp_joint" type="fixed">
    <parent link="ur_arm_ee_link"/>
    <child link="gripper_tcp_link"/>
    <origin xyz="0.2 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="gripper_left_finger_joint" type="fixed">
    <parent link="gripper_base_link"/>
    <child link="gripper_left_finger_link"/>
    <origin xyz="0.06 0.115 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="gripper_right_finger_joint" type="fixed">
    <parent link="gripper_base_link"/>
    <child link="gripper_right_finger_link"/>
    <origin xyz="0.06 -0.115 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
