"""Place orientations of a held cube: the task's, then the cube's symmetric turns the hand can hold.

A place pose fixes the object's orientation, and the grasp the pick took fixes the hand's on the
object, so together they fix where the hand must be. A cube rests the same in any of its 24
orientations, while the hand's pose does not: the arena's cabinet place turns the cube so that
a top grasp from the floor arrives horizontally, and for two of its four turns about the cube's
axis the palm (or TIAGo's fingers, which lie on its plane) is then under the cube, in the shelf.

:func:`turned_targets` gives, for a place whose task target has failed (the task's own pose comes
first, so a place that worked before still takes it), those symmetric turns of it whose open hand
stays above the cube's resting face (the hand's box, :func:`~vkc_up.robots.hand_geometry.hand_extent`,
held as the grasp holds it); the approach nearest the task's first (a turn about the approach axis
first), then the smaller turn, at most :data:`MAX_TURNS` - 1 of them. Other objects, a place with a
free axis, an object held through a tool and a robot without a described hand have none.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.motion.ik import IKTarget
from vkc_up.robots.hand_geometry import hand_extent

#: The most place orientations a place tries (each an IK search out of the action's budget).
MAX_TURNS = 4
#: How far (m) below the cube's resting face the hand's box may reach (the box is conservative:
#: a fingertip's box corner).
FACE_TOLERANCE = 1e-3


@lru_cache(maxsize=1)
def cube_turns() -> tuple[np.ndarray, ...]:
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
    return tuple(out)


def turned_places(place: np.ndarray, tool_in_obj: np.ndarray, extent, face: float) -> list[np.ndarray]:
    """The cube's symmetric turns of the place pose ``place`` (4 x 4) that keep the hand's box
    ``extent``, held at ``tool_in_obj`` (the tool frame in the cube's frame), above the resting
    face at height ``face``: the approach nearest ``place``'s first, then the smaller turn; at most
    :data:`MAX_TURNS` - 1 (the task's own pose not among them)."""
    corners = np.column_stack([extent.corners, np.ones(8)])
    approach = (place @ tool_in_obj)[:3, 0]
    ranked = []
    for k, turn in enumerate(cube_turns()[1:]):
        T = place.copy()
        T[:3, :3] = place[:3, :3] @ turn
        hand = T @ tool_in_obj
        if float((corners @ hand.T)[:, 2].min()) < face - FACE_TOLERANCE:
            continue  # the hand under the cube, in what it rests on
        # rounded: turns about the approach tie at 1 up to rounding, and the tie goes to the smaller turn
        ranked.append((-round(float(hand[:3, 0] @ approach), 9), k, T))
    ranked.sort(key=lambda r: r[:2])
    return [T for _, _, T in ranked[:MAX_TURNS - 1]]


def turned_targets(session, obj, target: IKTarget) -> list[IKTarget]:
    """The symmetric turns of the place ``target`` (the held cube's root) a place of ``obj`` tries
    after the target itself, in order (see the module docstring); none for other places."""
    robot = session.robot
    if obj.model != "cube" or target.free_axis is not None or session.vkc.attached != [obj.name] \
            or robot.hand is None:
        return []
    extent = hand_extent(robot)
    if extent is None:
        return []
    w, b = session.world, session.body
    world_tool = robot.tool.tool_pose(se3.pose_to_matrix(*w.link_pose(b, session.ee_link)))
    tool_in_obj = np.linalg.solve(se3.pose_to_matrix(*w.link_pose(b, target.link)), world_tool)
    face = float(target.position[2]) - float(obj.params.get("size", 0.08)) / 2.0
    out = []
    for T in turned_places(se3.pose_to_matrix(target.position, target.orientation), tool_in_obj, extent, face):
        xyz, quat = se3.matrix_to_pose(T)
        out.append(IKTarget(target.link, tuple(map(float, xyz)), tuple(map(float, quat))))
    return out
