"""Models and chains the kinematics tests share: a small gripper URDF with mimic joints, three VKCs
of the husky_ur5e holding objects (a cabinet door, a drawer, a stick with a cube on it) and random
joint vectors within a chain's limits."""

from __future__ import annotations

import numpy as np

from vkc_up.kinematics import VIRTUAL_BASE_JOINTS, VirtualKinematicChain, se3
from vkc_up.kinematics.models import cabinet, cube, drawer, husky_ur5e, stick
from vkc_up.kinematics.models.husky_ur5e import EE_LINK, HOME

GRIPPER = """<?xml version="1.0"?>
<robot name="g">
  <link name="base"/>
  <link name="palm"><collision><geometry><box size="0.1 0.1 0.05"/></geometry></collision></link>
  <link name="left"><collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="right"><collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="wrist" type="revolute"><parent link="base"/><child link="palm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="left_joint" type="prismatic"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0.05"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>
  <joint name="right_joint" type="prismatic"><parent link="palm"/><child link="right"/><origin xyz="0 -0.02 0.05"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/>
    <mimic joint="left_joint" multiplier="-1" offset="0.001"/></joint>
  <joint name="tip_joint" type="revolute"><parent link="left"/><child link="tip"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/><mimic joint="wrist" multiplier="2"/></joint>
</robot>
"""


def yaw_pose(x, y, z, yaw):
    """The pose at (x, y, z) turned by ``yaw`` about z."""
    return se3.pose_to_matrix([x, y, z], [0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


def cabinet_vkc():
    """The cabinet's door held at its handle (nominal grasp), the door at -0.4 rad."""
    m = cabinet()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME, base_pose=(0.3, 0.2, 0.1))
    v.add_object("cabinet", m.tree, pose=yaw_pose(1.5, 0.3, 0.0, np.pi), q={m.joint: -0.4})
    v.attach("cabinet", m.attach_link, grasp=(m.grasp_xyz, m.grasp_quat))
    return v, {"cabinet": m}


def drawer_vkc():
    """The drawer held where the hand is (achieved grasp), pulled out 0.2 m."""
    m = drawer()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME)
    v.add_object("drawer", m.tree, pose=yaw_pose(1.2, -0.2, 0.9, np.pi), q={m.joint: 0.2})
    v.attach("drawer", m.attach_link)
    return v, {"drawer": m}


def stick_cube_vkc(cube_joint="fixed"):
    """The stick held at its grip, the cube attached through it by a ``cube_joint`` joint."""
    s, c = stick(), cube()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME)
    v.add_object("stick", s.tree, pose=yaw_pose(0.8, 0.5, 0.8, -1.57))
    v.add_object("cube", c.tree, pose=yaw_pose(1.0, 1.2, 0.04, 0.3))
    v.attach("stick", s.attach_link, grasp=(s.grasp_xyz, s.grasp_quat))
    v.attach("cube", c.attach_link, joint_type=cube_joint)
    return v, {"stick": s, "cube": c}


#: The three chains by name, each built as ``(vkc, {object name: model})``.
BUILDERS = {"cabinet": cabinet_vkc, "drawer": drawer_vkc, "stick+cube": stick_cube_vkc}


def random_q(v, rng, n, base_range=None):
    """``n`` joint vectors of chain ``v`` (rows, in its joint order) drawn uniformly within its limits,
    the base's x and y within +-``base_range`` m when given."""
    cols = []
    for name in v.joint_names:
        lo, hi, _ = v.limits()[name]
        if base_range is not None and name in VIRTUAL_BASE_JOINTS[:2]:
            lo, hi = -base_range, base_range
        cols.append(rng.uniform(lo, hi, n))
    return np.stack(cols, axis=1)
