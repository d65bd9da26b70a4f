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


def _recheck_opening(task, pick, place, base=None):
    """Replay a pick + articulated place in a freshly built scene and re-check both paths densely:
    collision-free at 1 cm / 0.01 rad steps, the object's base within 5 mm / 0.05 rad along the
    opening. Returns the worst closure errors (m, rad)."""
    import numpy as np

    from vkc_up.motion.articulated import closure_errors
    from vkc_up.motion.session import MotionSession
    from vkc_up.motion.world import dense_path_contacts

    obj = task.objects[0]
    with MotionSession(task, **({} if base is None else {"base": base})) as s:
        s.allow_grasp(obj.name)
        assert dense_path_contacts(s.world, s.body, pick.joint_names, pick.path) == []
        s.set_q(dict(zip(pick.joint_names, pick.path[-1])))
        s.attach(obj.name)
        assert place.joint_names == s.joint_names
        assert np.allclose(place.path[0], [s.vkc.q[n] for n in place.joint_names], atol=1e-6)
        tip = s.vkc.tip_link
        tip_pose = s.world.link_pose(s.body, tip)
        assert dense_path_contacts(s.world, s.body, place.joint_names, place.path) == []
        pe, re = closure_errors(s.world, s.body, place.joint_names, place.path, tip, tip_pose)
        assert pe < 0.005 and re < 0.05
        return pe, re


@pytest.fixture
def recheck_opening():
    """The dense re-check of a pick + articulated place in a fresh scene (see ``_recheck_opening``)."""
    return _recheck_opening
