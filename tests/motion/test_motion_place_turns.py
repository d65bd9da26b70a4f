"""Place orientations of a held cube (:mod:`vkc_up.motion.place_turns`): its symmetric turns, the
hand kept above the face the cube rests on, the approach nearest the task's first."""

from __future__ import annotations

import numpy as np

from vkc_up.motion.place_turns import MAX_TURNS, cube_turns, turned_places
from vkc_up.robots.hand_geometry import HandExtent

#: a hand 0.2 m long behind the TCP, its palm and fingers 2-8 cm to one side (-y) of what it holds
HAND = HandExtent((-0.2, -0.08, -0.05), (0.05, -0.02, 0.05))


def test_the_cube_has_24_turns_identity_first():
    turns = cube_turns()
    assert len(turns) == 24 and np.allclose(turns[0], np.eye(3))
    assert len({tuple(np.round(m, 6).ravel()) for m in turns}) == 24
    assert all(np.allclose(m @ m.T, np.eye(3)) and np.isclose(np.linalg.det(m), 1.0) for m in turns)


def test_a_hand_under_the_cube_is_turned_to_hold_it_from_above():
    """The cabinet's case: the hand arrives horizontally (approach -y) with its palm under the cube
    (closing +z), which would put it in the shelf: every turn kept has the hand above the resting
    face, the first keeps the approach (a turn about it)."""
    place = np.eye(4)
    place[:3, 3] = (0.0, -2.0, 1.03)
    tool_in_obj = np.eye(4)
    tool_in_obj[:3, :3] = np.column_stack([(0, -1, 0), (0, 0, 1), (-1, 0, 0)])  # approach, closing, cross
    tool_in_obj[:3, 3] = (0.0, 0.075, 0.0)
    face = 1.0
    hand = place @ tool_in_obj
    corners = np.column_stack([HAND.corners, np.ones(8)])
    assert (corners @ hand.T)[:, 2].min() < face  # as the task puts it: the palm in the shelf
    turned = turned_places(place, tool_in_obj, HAND, face)
    assert 0 < len(turned) <= MAX_TURNS - 1
    for T in turned:
        h = T @ tool_in_obj
        assert (corners @ h.T)[:, 2].min() >= face - 1e-3
        assert np.allclose(T[:3, 3], place[:3, 3])  # the cube's centre stays where the task puts it
    first = turned[0] @ tool_in_obj
    assert np.allclose(first[:3, 0], hand[:3, 0]) and np.allclose(first[:3, 1], (0, 0, -1))  # palm on top
