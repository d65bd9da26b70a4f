"""A small arm on a mobile base, written as URDF text, for the SRDF and robot-file tests."""

from __future__ import annotations

import pytest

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


@pytest.fixture
def arm_urdf(tmp_path):
    """The mini arm's URDF file."""
    path = tmp_path / "mini.urdf"
    path.write_text(ARM_URDF)
    return path


@pytest.fixture
def arm_tree(arm_urdf):
    """The mini arm's kinematic tree."""
    from vkc_up.kinematics import load_urdf

    return load_urdf(arm_urdf)
