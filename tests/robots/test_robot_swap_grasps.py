"""Swapping a task's robot (vkc_up.pipeline.robot_swap): which grasps move to the new hand, and the
up-front refusal when an object is wider than the new hand opens."""

from __future__ import annotations

import pytest

from vkc_up.errors import TaskSpecError
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.scene.generators import arena, rearrange


def _grasp(task, name):
    return next(o.grasp for o in task.objects if o.name == name)


def test_a_grasp_made_through_the_stick_belongs_to_the_stick_and_is_not_carried():
    task = arena()
    swapped = with_robot(task, "kuka_iiwa")
    # the cube is fetched by the stick's tip: its grasp stays; the stick's own grasp is the hand's
    assert _grasp(swapped, "marker0") == _grasp(task, "marker0")
    assert _grasp(swapped, "stick0") != _grasp(task, "stick0")


def test_the_hands_grasps_are_carried_through_the_tool_frames():
    task = rearrange(1, seed=2)
    assert _grasp(with_robot(task, "panda"), "ball_1") != _grasp(task, "ball_1")


@pytest.mark.parametrize("robot", ["panda", "erd_tiago"])
def test_the_arena_is_refused_up_front_for_a_hand_narrower_than_its_cube(robot):
    with pytest.raises(TaskSpecError, match=rf"task 'arena' with robot '{robot}': marker0 is 0\.20 m across .*"
                                            r"wider than the 0\.080 m"):
        with_robot(arena(), robot)
