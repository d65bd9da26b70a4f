<?xml version="1.0"?>
<robot name="box_drawer">
  <link name="body">
    <inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.5 0.5 0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.55"/><geometry><box size="0.5 0.5 0.1"/></geometry></collision>
    <collision><origin xyz="-0.22 0 0.3"/><geometry><box size="0.06 0.5 0.4"/></geometry></collision>
  </link>
  <link name="tray">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.36 0.4 0.02"/></geometry></collision>
  </link>
  <link name="handle">
    <inertial><mass value="0.1"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.03 0.12 0.03"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="body"/><child link="tray"/><origin xyz="0.05 0 0.3"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.35" effort="10" velocity="0.5"/>
  </joint>
  <joint name="handle_fixed" type="fixed">
    <parent link="tray"/><child link="handle"/><origin xyz="0.22 0 0"/>
  </joint>
</robot>
