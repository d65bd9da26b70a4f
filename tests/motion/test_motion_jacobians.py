"""The Jacobians the motion layer hands to the action layer and to trajopt (``ik.Jacobian``,
``ik.point_jacobian``, ``BulletModel.point_jacobian`` / ``link_jacobian``) equal central finite
differences of the world's own forward kinematics, on a user-style URDF whose links have rotated
inertial frames (PyBullet reports a joint axis in the child's centre-of-mass frame) and a mimic
joint downstream of the solved joints (PyBullet loads it as an independent joint)."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from vkc_up.kinematics import se3
from vkc_up.motion.ik import Jacobian, point_jacobian
from vkc_up.motion.trajopt.bullet_model import BulletModel
from vkc_up.motion.world import World

#: central differences on PyBullet's single-precision link states: noise ~1e-7 / H, error ~H^2
H = 1e-3
TOL = 2e-3

URDF = """<?xml version="1.0"?>
<robot name="user_arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.05 0.01 0.1" rpy="0.7 -0.4 1.1"/><mass value="1"/>
    <inertia ixx="1e-2" iyy="1e-2" izz="1e-2" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.05 0.05 0.3"/></geometry></collision></link>
  <link name="slider"><inertial><origin xyz="0.01 0.02 0" rpy="0.3 0.5 0.2"/><mass value="0.1"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.02 0.02 0.05"/></geometry></collision></link>
  <link name="tip"><inertial><origin xyz="0 0 0.02" rpy="-0.6 0.2 0.9"/><mass value="0.05"/>
    <inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0.1 0 0.2" rpy="0.4 -0.2 1.0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="slider"/>
    <origin xyz="0 0.02 0.3" rpy="0 0.3 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.2" velocity="0.1" effort="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="slider"/><child link="tip"/>
    <origin xyz="0.1 0 0.05" rpy="0.2 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-6" upper="6" velocity="1" effort="1"/>
    <mimic joint="shoulder" multiplier="-1.5" offset="0.2"/></joint>
</robot>
"""

NAMES = ["shoulder", "slide"]
#: a point fixed to the tip link, in the tip's URDF frame
LOCAL = np.array([0.03, -0.02, 0.07])


@pytest.fixture
def arm(tmp_path):
    path = tmp_path / "user_arm.urdf"
    path.write_text(URDF)
    w = World()
    yield w, w.add_urdf("arm", str(path))
    w.close()


def _frame(world, body, link):
    return se3.pose_to_matrix(*world.link_pose(body, link))


def _finite_differences(world, body, link, q, local=LOCAL):
    """(6, n) Jacobian of the point ``local`` (in ``link``'s frame) by central differences of
    world.link_pose."""
    jac = np.zeros((6, len(NAMES)))
    for c in range(len(NAMES)):
        frames = []
        for s in (1.0, -1.0):
            qs = np.array(q, float)
            qs[c] += s * H
            world.set_q_array(body, NAMES, qs)  # moves the mimic follower with its driver
            frames.append(_frame(world, body, link))
        (ta, tb) = frames
        jac[:3, c] = (ta[:3, :3] @ local + ta[:3, 3] - tb[:3, :3] @ local - tb[:3, 3]) / (2 * H)
        jac[3:, c] = se3.rotation_log(ta[:3, :3] @ tb[:3, :3].T) / (2 * H)
    world.set_q_array(body, NAMES, np.asarray(q, float))
    return jac


def _configurations(n=6):
    rng = np.random.default_rng(0)
    return np.column_stack([rng.uniform(-2.5, 2.5, n), rng.uniform(0.02, 0.18, n)])


def test_the_body_has_the_quirks_this_file_is_about(arm):
    world, body = arm
    assert list(body.mimic) == ["wrist"]  # a follower, not a solved joint
    # PyBullet's axis of "slide" is in the rotated centre-of-mass frame, not the URDF's (0, 1, 0)
    reported = pb.getJointInfo(body.uid, body.joints["slide"], physicsClientId=world.cid)[13]
    assert np.abs(np.asarray(reported) - (0.0, 1.0, 0.0)).max() > 0.1


def test_ik_jacobian_matches_finite_differences(arm):
    world, body = arm
    tip = body.link_index["tip"]
    jac = Jacobian(world, body, tip, NAMES)
    for q in _configurations():
        world.set_q_array(body, NAMES, q)
        t = _frame(world, body, tip)
        point = t[:3, :3] @ LOCAL + t[:3, 3]
        fd = _finite_differences(world, body, tip, q)
        np.testing.assert_allclose(jac(point), fd, atol=TOL)
        np.testing.assert_allclose(point_jacobian(world, body, tip, point, NAMES), fd[:3], atol=TOL)


def test_ik_jacobian_of_a_link_origin_matches_finite_differences(arm):
    world, body = arm
    slider = body.link_index["slider"]
    for q in _configurations(3):
        world.set_q_array(body, NAMES, q)
        np.testing.assert_allclose(Jacobian(world, body, slider, NAMES)(),
                                   _finite_differences(world, body, slider, q, np.zeros(3)), atol=TOL)


def test_trajopt_model_jacobians_match_finite_differences(arm):
    world, body = arm
    model = BulletModel(world, body, NAMES)
    tip = body.link_index["tip"]
    for q in _configurations():
        fd = _finite_differences(world, body, tip, q)
        origin = _finite_differences(world, body, tip, q, np.zeros(3))
        model.invalidate()  # the differences moved the body
        t = model.link_pose("tip", q)
        np.testing.assert_allclose(model.point_jacobian(tip, t[:3, :3] @ LOCAL + t[:3, 3]), fd, atol=TOL)
        np.testing.assert_allclose(model.link_jacobian("tip", q), origin, atol=TOL)
