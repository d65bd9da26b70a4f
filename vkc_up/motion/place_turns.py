"""Place orientations of a held cube: the task's, then the cube's symmetric turns the hand can hold.

A place pose fixes the object's orientation, and the grasp the pick took fixes the hand's on the
object, so together they fix where the hand must be. A cube rests the same in any of its 24
orientations, while the hand's pose does not: the arena's cabinet place turns the cube so that
a top grasp from the floor arrives horizontally, and for two of its four turns about the cube's
axis the palm (or TIAGo's fingers, which lie on its plane) is then under the cube, in the shelf.

:func:`place_targets` gives the task's target first (so a place that worked before still takes
it), then those symmetric turns of it whose open hand stays above the cube's resting face (the
hand's box, :func:`~vkc_up.robots.hand_geometry.hand_extent`, held as the grasp holds it); the
approach nearest the task's first (a turn about the approach axis first), then the smaller turn,
at most :data:`MAX_TURNS` in all. Other objects, a place with a free axis, an object held through
a tool and a robot without a described hand keep the task's target alone.
"""

from __future__ import annotations

import itertools

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.motion.ik import IKTarget
from vkc_up.robots.hand_geometry import hand_extent

#: The most place orientations a place tries (each an IK search out of the action's budget).
MAX_TURNS = 4
#: How far (m) below the cube's resting face the hand's box may reach (the box is conservative:
#: a fingertip's box corner).
FACE_TOLERANCE = 1e-3


def cube_turns() -> list[np.ndarray]:
    """The cube's 24 rotations (signed permutation matrices of determinant 1), identity first."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            m = np.zeros((3, 3))
            for row, (col, sign) in enumerate(zip(perm, signs)):
                m[row, col] = sign
            if np.linalg.det(m) > 0.5:
                out.append(m)
    out.sort(key=lambda m: (-np.trace(m), tuple(m.ravel())))  # identity, then by angle
    return out


def turned_places(place: np.ndarray, tool_in_obj: np.ndarray, extent, face: float) -> list[np.ndarray]:
    """The cube's symmetric turns of the place pose ``place`` (4 x 4) that keep the hand's box
    ``extent``, held at ``tool_in_obj`` (the tool frame in the cube's frame), above the resting
    face at height ``face``: the approach nearest ``place``'s first, then the smaller turn; at most
    :data:`MAX_TURNS` - 1 (the task's own pose not among them)."""
    lo, hi = np.asarray(extent.lo), np.asarray(extent.hi)
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    approach = (place @ tool_in_obj)[:3, 0]
    ranked = []
    for k, turn in enumerate(cube_turns()[1:]):
        T = place.copy()
        T[:3, :3] = place[:3, :3] @ turn
        hand = T @ tool_in_obj
        if float((corners @ hand.T)[:, 2].min()) < face - FACE_TOLERANCE:
            continue  # the hand under the cube, in what it rests on
        ranked.append((-float(hand[:3, 0] @ approach), k, T))
    ranked.sort(key=lambda r: r[:2])
    return [T for _, _, T in ranked[:MAX_TURNS - 1]]


def place_targets(session, obj, target: IKTarget) -> list[IKTarget]:
    """The targets (poses of the held cube's root) a place of ``obj`` tries, in order (see the
    module docstring)."""
    robot = session.robot
    if obj.model != "cube" or target.free_axis is not None or session.vkc.attached != [obj.name] \
            or robot.hand is None:
        return [target]
    extent = hand_extent(robot)
    if extent is None:
        return [target]
    w, b = session.world, session.body
    tool = robot.tool
    world_tool = se3.pose_to_matrix(*w.link_pose(b, session.ee_link)) @ tool.tcp @ se3.inverse(tool.canonical_to_tcp())
    tool_in_obj = np.linalg.solve(se3.pose_to_matrix(*w.link_pose(b, target.link)), world_tool)
    face = float(target.position[2]) - float(obj.params.get("size", 0.08)) / 2.0
    out = [target]
    for T in turned_places(se3.pose_to_matrix(target.position, target.orientation), tool_in_obj, extent, face):
        xyz, quat = se3.matrix_to_pose(T)
        out.append(IKTarget(target.link, tuple(map(float, xyz)), tuple(map(float, quat))))
    return out
