"""The kinematic chain of a PyBullet body's link (vkc_up.motion.body_chain), which the IK iterates on,
equals PyBullet's own link frames (1e-6: PyBullet keeps link states in single precision) and the
Jacobian of the URDF's KinematicTree, on KUKA's iiwa, husky_ur5e on a moved base, the exported VKC
holding a cabinet, and a gripper with mimic joints and a rotated inertial frame; joints outside the
columns are held at the world's values."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.kinematics import VirtualKinematicChain, load_urdf, se3, write_urdf
from vkc_up.kinematics.models import cabinet, husky_ur5e
from vkc_up.kinematics.models.husky_ur5e import EE_LINK, HOME
from vkc_up.motion.body_chain import base_frame, body_chain
from vkc_up.motion.world import World

TOL = 1e-6

MIMIC = """<?xml version="1.0"?>
<robot name="g">
  <link name="base"/>
  <link name="palm"><collision><geometry><box size="0.1 0.1 0.05"/></geometry></collision></link>
  <link name="left"><inertial><origin xyz="0.01 0.02 0" rpy="0.3 0 0.2"/><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.01 0.02 0.05"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="wrist" type="revolute"><parent link="base"/><child link="palm"/><axis xyz="0 0.6 0.8"/>
    <origin xyz="0.1 0 0.2" rpy="0.4 -0.2 1.0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="left_joint" type="prismatic"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0.05"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>
  <joint name="tip_joint" type="revolute"><parent link="left"/><child link="tip"/><origin xyz="0.1 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-6" upper="6" velocity="1" effort="1"/>
    <mimic joint="wrist" multiplier="2" offset="0.1"/></joint>
</robot>
"""


def _check_every_link(world, body, tree, names, rng, n=10):
    """Chain pose of every link against PyBullet's, its Jacobian against the tree's (of the same
    URDF, on the body's base), at random values of ``names``."""
    worst = 0.0
    for link_name, link in body.link_index.items():
        if link < 0:
            continue
        chain = body_chain(world, body, link, names)
        base = base_frame(world, body)
        held = {k: v for k, v in world.get_q(body).items() if k not in names}
        lo, hi = np.array([body.limits[k] for k in names]).T
        for q in rng.uniform(np.maximum(lo, -3), np.minimum(hi, 3), (n, len(names))):
            world.set_q_array(body, names, q)
            pose, j = chain.pose_and_jacobian(q, base)
            pos, orn = world.link_pose(body, link)
            values = held | dict(zip(names, q))
            worst = max(worst, np.abs(pose - se3.pose_to_matrix(pos, orn)).max(),
                        np.abs(j - tree.jacobian(link_name, values, names, base)).max())
    assert worst < TOL
    return worst


@pytest.fixture
def world():
    w = World()
    yield w
    w.close()


def test_kuka_links_match_pybullet(world, kuka_urdf):
    b = world.add_urdf("kuka", kuka_urdf)
    _check_every_link(world, b, load_urdf(kuka_urdf), list(b.joints), np.random.default_rng(0))


def test_husky_on_a_moved_base_matches_pybullet(world, tmp_path):
    write_urdf(husky_ur5e(), tmp_path / "husky.urdf")
    b = world.add_urdf("husky", str(tmp_path / "husky.urdf"), position=(1.5, -0.7, 0.2),
                       orientation=(0.0, 0.0, np.sin(0.6), np.cos(0.6)))
    _check_every_link(world, b, husky_ur5e(), list(b.joints), np.random.default_rng(1))


def test_exported_vkc_holding_a_cabinet_matches_pybullet(world, tmp_path):
    m = cabinet()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME, base_pose=(0.3, 0.2, 0.1))
    v.add_object("cabinet", m.tree, pose=se3.pose_to_matrix([1.5, 0.3, 0.0], [0, 0, 1, 0]), q={m.joint: -0.4})
    v.attach("cabinet", m.attach_link, grasp=(m.grasp_xyz, m.grasp_quat))
    v.to_urdf(tmp_path / "vkc.urdf")
    b = world.add_urdf("vkc", str(tmp_path / "vkc.urdf"))
    assert len(b.joints) == len(v.joint_names) == 10
    _check_every_link(world, b, v.tree, list(b.joints), np.random.default_rng(2), n=5)


def test_mimic_joints_follow_and_other_joints_are_held(world, tmp_path):
    path = tmp_path / "g.urdf"
    path.write_text(MIMIC)
    b = world.add_urdf("g", str(path))
    assert list(b.mimic) == ["tip_joint"]
    rng = np.random.default_rng(3)
    tree = load_urdf(MIMIC)
    _check_every_link(world, b, tree, ["wrist", "left_joint"], rng)
    world.set_q(b, {"left_joint": 0.03})  # held at 0.03 in a chain over the wrist alone
    _check_every_link(world, b, tree, ["wrist"], rng)
