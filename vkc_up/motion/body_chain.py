"""The :class:`~vkc_up.kinematics.serial.SerialChain` of a link of a PyBullet body, from the frames
PyBullet loaded the body with.

PyBullet keeps a link's centre of mass relative to its URDF frame (the local inertial frame ``I`` of
``getDynamicsInfo``) and a joint between centres of mass (``getJointInfo``): the joint's position in
the parent's centre-of-mass frame (``parentFramePos`` ``p``), the rotation from the child's
centre-of-mass frame to the parent's as the conjugate quaternion (``parentFrameOrn`` ``r``), the axis in
the child's centre-of-mass frame. The joint's URDF origin is therefore
``I_parent @ [R(r*), p] @ Rot(I_child)^T``, its axis ``Rot(I_child) @ axis``, and the child's URDF
frame ``T_parent @ origin @ M(q)`` as in :mod:`vkc_up.kinematics.tree`. The chain evaluates the pose and the Jacobian of the link without
setting the body's joints in PyBullet, so an iterative solver only writes its final configuration
back to the world (for the collision check).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pybullet as pb

from vkc_up.kinematics.se3 import pose_to_matrix
from vkc_up.kinematics.serial import ChainStep, SerialChain
from vkc_up.motion.world import Body, World

_KINDS = {pb.JOINT_REVOLUTE: "revolute", pb.JOINT_PRISMATIC: "prismatic", pb.JOINT_FIXED: "fixed"}


def _inertial(world: World, body: Body, link: int) -> np.ndarray:
    """The link's centre-of-mass frame in its URDF frame (4x4)."""
    dyn = pb.getDynamicsInfo(body.uid, link, physicsClientId=world.cid)
    return pose_to_matrix(dyn[3], dyn[4])


def body_chain(world: World, body: Body, link: int, names: Sequence[str]) -> SerialChain:
    """The chain of ``body``'s link ``link`` (PyBullet index) over the joints ``names`` (its columns);
    the other joints on the path are held at their current values in the world, mimic joints follow
    their drivers. Its ``base`` is the body's base frame, :meth:`World.link_pose` of link ``-1``."""
    col = {n: i for i, n in enumerate(names)}
    follows = {idx: m for idx, m in body.mimic.values()}
    path = []
    i = link
    while i != -1:
        path.append(i)
        i = body.parent[i]
    steps = []
    for i in reversed(path):
        info = pb.getJointInfo(body.uid, i, physicsClientId=world.cid)
        child = _inertial(world, body, i)[:3, :3]
        x, y, z, w = info[15]  # the rotation from the child's centre-of-mass frame to the parent's
        origin = _inertial(world, body, body.parent[i]) @ pose_to_matrix(info[14], (-x, -y, -z, w))
        origin[:3, :3] = origin[:3, :3] @ child.T
        kind = _KINDS.get(info[2])
        if kind is None or kind == "fixed":
            steps.append(ChainStep(origin))
            continue
        name, axis = info[1].decode(), tuple((child @ np.asarray(info[13], float)).tolist())
        mimic = follows.get(i)
        if name in col:
            steps.append(ChainStep(origin, kind, axis, col[name]))
        elif mimic is not None and mimic.joint in col:
            steps.append(ChainStep(origin, kind, axis, col[mimic.joint], mimic.multiplier, mimic.offset))
        else:
            value = pb.getJointState(body.uid, i, physicsClientId=world.cid)[0]
            steps.append(ChainStep(origin, kind, axis, None, 1.0, float(value)))
    return SerialChain(steps, len(col))


def base_frame(world: World, body: Body) -> np.ndarray:
    """World pose (4x4) of the body's base URDF frame."""
    pos, orn = world.link_pose(body, -1)
    return pose_to_matrix(pos, orn)
