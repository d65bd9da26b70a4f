"""A small arm on a mobile base (a wheel, two revolute joints, a prismatic finger) as URDF and SRDF text,
and the marker of tests that need the optional ``example-robot-data`` package."""

import pytest

from vkc_up.kinematics.urdf_source import installed_share_dir

#: Tests of the shipped robots built from ``example-robot-data`` (the ``robots`` / ``test`` extras).
needs_erd = pytest.mark.skipif(installed_share_dir("example-robot-data") is None,
                               reason="example-robot-data is not installed (pip install 'vkc_up[robots]')")

ARM_URDF = """<?xml version="1.0"?>
<robot name="mini">
  <link name="base"><collision><geometry><box size="0.4 0.3 0.2"/></geometry></collision></link>
  <link name="wheel"/>
  <link name="l1"><collision><geometry><cylinder radius="0.03" length="0.3"/></geometry></collision></link>
  <link name="l2"><collision><geometry><cylinder radius="0.03" length="0.3"/></geometry></collision></link>
  <link name="flange"/>
  <link name="finger"><collision><geometry><box size="0.02 0.02 0.05"/></geometry></collision></link>
  <joint name="wheel_joint" type="continuous"><parent link="base"/><child link="wheel"/>
    <origin xyz="0 0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" velocity="1" effort="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="flange"/><origin xyz="0 0 0.3"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="flange"/><child link="finger"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>
</robot>
"""

MINI_SRDF = """<?xml version="1.0"?>
<robot name="mini">
  <virtual_joint name="odom" type="planar" parent_frame="odom" child_link="base"/>
  <group name="arm">
    <chain base_link="base" tip_link="flange"/>
  </group>
  <group name="hand">
    <link name="finger"/>
  </group>
  <group name="by_joints">
    <joint name="j2"/>
    <joint name="tool_joint"/>
    <joint name="j1"/>
  </group>
  <group name="whole">
    <group name="arm"/>
    <group name="hand"/>
    <joint name="j1"/>
  </group>
  <group_state name="home" group="arm">
    <joint name="j1" value="0.5"/>
    <joint name="j2" value="-0.25"/>
  </group_state>
  <end_effector name="gripper" parent_link="flange" group="hand" parent_group="arm"/>
  <disable_collisions link1="base" link2="l1" reason="Adjacent"/>
  <disable_collisions link1="l2" link2="finger" reason="Never"/>
  <passive_joint name="wheel_joint"/>
</robot>
"""
