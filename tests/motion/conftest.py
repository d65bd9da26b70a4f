"""Fixtures of the motion tests: small URDFs written to a temporary folder, PyBullet DIRECT worlds."""

from __future__ import annotations

import pytest

SLIDER = """<?xml version="1.0"?>
<robot name="slider">
  <link name="root"/>
  <link name="carriage">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision>
  </link>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="root"/><child link="carriage"/><origin xyz="0 0 0.5"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="turn" type="revolute">
    <parent link="carriage"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/>
  </joint>
</robot>
"""


@pytest.fixture
def slider_urdf(tmp_path):
    """A prismatic carriage carrying a 0.5 m revolute bar (2 cm thick), root fixed at z = 0.5."""
    p = tmp_path / "slider.urdf"
    p.write_text(SLIDER)
    return str(p)


@pytest.fixture
def kuka_urdf():
    """PyBullet's KUKA iiwa (7 revolute joints)."""
    import pybullet_data

    return pybullet_data.getDataPath() + "/kuka_iiwa/model.urdf"
