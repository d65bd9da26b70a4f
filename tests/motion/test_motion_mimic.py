"""The PyBullet world moves a mimic joint with its driver (PyBullet loads it as an independent joint)
and keeps it out of the body's degrees of freedom; loading a URDF prints nothing."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.kinematics import load_urdf
from vkc_up.motion.world import World

GRIPPER = """<?xml version="1.0"?>
<robot name="g">
  <link name="palm"><collision><geometry><box size="0.1 0.1 0.05"/></geometry></collision></link>
  <link name="left"><collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="right"><collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="frame_without_inertia"/>
  <joint name="left_joint" type="prismatic"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0.05"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>
  <joint name="right_joint" type="prismatic"><parent link="palm"/><child link="right"/><origin xyz="0 -0.02 0.05"/>
    <axis xyz="0 1 0"/><limit lower="-0.04" upper="0" velocity="0.1" effort="1"/>
    <mimic joint="left_joint" multiplier="-1" offset="0.001"/></joint>
  <joint name="frame_joint" type="fixed"><parent link="left"/><child link="frame_without_inertia"/></joint>
</robot>
"""


@pytest.fixture
def gripper_urdf(tmp_path):
    path = tmp_path / "g.urdf"
    path.write_text(GRIPPER)
    return path


def test_set_q_moves_the_mimic_joint(gripper_urdf):
    tree = load_urdf(gripper_urdf)
    with World() as w:
        b = w.add_urdf("g", gripper_urdf)
        assert list(b.joints) == ["left_joint"] and list(b.mimic) == ["right_joint"]
        for setter in (lambda q: w.set_q(b, {"left_joint": q}), lambda q: w.set_q_array(b, ["left_joint"], [q])):
            setter(0.03)
            pos, _ = w.link_pose(b, "right")
            assert pos == pytest.approx(tree.fk({"left_joint": 0.03})["right"][:3, 3], abs=1e-7)
            setter(0.0)
            assert w.link_pose(b, "right")[0] == pytest.approx([0, -0.019, 0.05], abs=1e-7)


def test_loading_prints_nothing(gripper_urdf, capfd):
    with World() as w:
        w.add_urdf("g", gripper_urdf)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_the_mimic_follower_keeps_numpy_values(gripper_urdf):
    with World() as w:
        b = w.add_urdf("g", gripper_urdf)
        w.set_q_array(b, ["left_joint"], np.array([0.02]))
        assert w.link_pose(b, "right")[0][1] == pytest.approx(-0.02 - 0.019)
