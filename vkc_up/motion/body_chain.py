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

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from vkc_up.kinematics.se3 import pose_to_matrix
from vkc_up.kinematics.serial import ChainStep, SerialChain
from vkc_up.motion.world import Body, World

_KINDS = {pb.JOINT_REVOLUTE: "revolute", pb.JOINT_PRISMATIC: "prismatic", pb.JOINT_FIXED: "fixed"}


@dataclass(frozen=True)
class _Joint:
    """One joint of a loaded body, in URDF terms (see the module docstring)."""

    name: str
    kind: str
    origin: np.ndarray
    axis: tuple[float, float, float]


class _BodyTable:
    """The joints of one loaded body and the chains built on them: a body's frames never change
    once PyBullet has loaded it, and the IK builds a chain for every solve."""

    MAX_CHAINS = 256

    def __init__(self, world: World, body: Body) -> None:
        c, uid = world.cid, body.uid
        self.key = (uid, tuple(body.parent.items()))  # what the table was read from
        inertial = {i: pose_to_matrix(*pb.getDynamicsInfo(uid, i, physicsClientId=c)[3:5])
                    for i in [-1, *body.parent]}
        self.joints: dict[int, _Joint] = {}
        for i, parent in body.parent.items():
            info = pb.getJointInfo(uid, i, physicsClientId=c)
            child = inertial[i][:3, :3]
            x, y, z, w = info[15]  # the rotation from the child's centre-of-mass frame to the parent's
            origin = inertial[parent] @ pose_to_matrix(info[14], (-x, -y, -z, w))
            origin[:3, :3] = origin[:3, :3] @ child.T
            axis = tuple((child @ np.asarray(info[13], float)).tolist())
            self.joints[i] = _Joint(body.joint_names[i], _KINDS.get(info[2], "fixed"), origin, axis)
        self.chains: dict[tuple, SerialChain] = {}


#: id(body) -> its table, dropped when the body object is (see _table)
_TABLES: dict[int, _BodyTable] = {}


def _table(world: World, body: Body) -> _BodyTable:
    table = _TABLES.get(id(body))
    if table is not None and table.key != (body.uid, tuple(body.parent.items())):
        table = None  # the Body now stands for another PyBullet body: read it again
    if table is None:
        if id(body) not in _TABLES:
            weakref.finalize(body, _TABLES.pop, id(body), None)
        table = _TABLES[id(body)] = _BodyTable(world, body)
    return table


def body_chain(world: World, body: Body, link: int, names: Sequence[str]) -> SerialChain:
    """The chain of ``body``'s link ``link`` (PyBullet index) over the joints ``names`` (its columns);
    the other joints on the path are held at their current values in the world, mimic joints follow
    their drivers. Its ``base`` is the body's base frame, :meth:`World.link_pose` of link ``-1``."""
    table = _table(world, body)
    col = {n: i for i, n in enumerate(names)}
    follows = {idx: m for idx, m in body.mimic.values()}
    path = []
    i = link
    while i != -1:
        path.append(i)
        i = body.parent[i]
    path.reverse()
    held = [i for i in path if table.joints[i].kind != "fixed" and table.joints[i].name not in col
            and not (i in follows and follows[i].joint in col)]
    values = [s[0] for s in pb.getJointStates(body.uid, held, physicsClientId=world.cid)] if held else []
    key = (link, tuple(names), tuple(values))
    chain = table.chains.get(key)
    if chain is not None:
        return chain
    value = dict(zip(held, values))
    steps = []
    for i in path:
        j, mimic = table.joints[i], follows.get(i)
        if j.kind == "fixed":
            steps.append(ChainStep(j.origin))
        elif j.name in col:
            steps.append(ChainStep(j.origin, j.kind, j.axis, col[j.name]))
        elif mimic is not None and mimic.joint in col:
            steps.append(ChainStep(j.origin, j.kind, j.axis, col[mimic.joint], mimic.multiplier, mimic.offset))
        else:
            steps.append(ChainStep(j.origin, j.kind, j.axis, None, 1.0, float(value[i])))
    if len(table.chains) >= table.MAX_CHAINS:
        table.chains.clear()
    chain = table.chains[key] = SerialChain(steps, len(col))
    return chain


@dataclass(frozen=True)
class JointTerm:
    """A joint that moves when a joint vector over ``names`` changes (see :func:`joint_terms`).

    Attributes:
        index: PyBullet joint index (= its child link's index).
        column: position in ``names`` of the value that drives it.
        multiplier: its motion per unit of that value (1 for a named joint, a mimic's multiplier).
        axis: unit axis in its child link's URDF frame (not PyBullet's centre-of-mass frame).
        prismatic: a prismatic joint (else revolute).
    """

    index: int
    column: int
    multiplier: float
    axis: tuple[float, float, float]
    prismatic: bool


def joint_terms(world: World, body: Body, names: Sequence[str]) -> list[JointTerm]:
    """The joints driven by ``names``: each named joint, then each mimic follower of one. A
    Jacobian from PyBullet's link frames sums ``multiplier * column`` over them, with the world axis
    ``R_child @ axis`` (the joint frame is the child link's URDF frame)."""
    joints = _table(world, body).joints
    terms = [JointTerm(body.joints[n], c, 1.0, joints[body.joints[n]].axis,
                       body.joint_type[n] == "prismatic") for c, n in enumerate(names)]
    terms += [JointTerm(i, c, float(m.multiplier), joints[i].axis, joints[i].kind == "prismatic")
              for i, c, m in body.followers(names)]
    return terms


def base_frame(world: World, body: Body) -> np.ndarray:
    """World pose (4x4) of the body's base URDF frame."""
    pos, orn = world.link_pose(body, -1)
    return pose_to_matrix(pos, orn)
