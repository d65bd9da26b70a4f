"""A task may pin its written grasp (``grasp: {..., pin: true}``): a pick then tries that grasp alone,
never the grasp candidates (vkc_up.motion.grasp_candidates), and fails in one line naming it.

On a one-cube rearrangement with the shipped ``panda`` whose cube grasp comes from below the cube
(through the table, so no configuration reaches it): unpinned, the pick goes on to the top grasps and
succeeds; pinned, it fails, and the reason names the pinned grasp.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vkc_up.motion.actions import ActionRunner
from vkc_up.motion.grasp_candidates import grasp_candidates
from vkc_up.motion.session import MotionSession
from vkc_up.kinematics import se3
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.scene import Pose
from vkc_up.scene.generators import rearrange
from vkc_up.errors import TaskSpecError
from vkc_up.scene.spec import Grasp

ROBOT = "panda"


def _from_below(task, pin: bool):
    """The task with the cube grasped from below: the approach axis up, the TCP at the centre."""
    from vkc_up.robots import task_robot

    robot = task_robot(task.robot.model, task.robot.params)
    cube = task.objects[0]
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = (0, 0, 1), (1, 0, 0), (0, -1, 0)  # x approach (up), y closing
    xyz, quat = se3.matrix_to_pose(robot.tool.ee_grasp(T))
    grasp = Grasp(cube.grasp.link, Pose(tuple(map(float, xyz)), tuple(map(float, quat))), pin=pin)
    return dataclasses.replace(task, objects=(dataclasses.replace(cube, grasp=grasp),))


def _pick(pin: bool):
    task = with_robot(rearrange(1, seed=2, robot=ROBOT), ROBOT)
    task = _from_below(task, pin)
    with MotionSession(task) as s:
        candidates = grasp_candidates(s, task.objects[0])
        res = ActionRunner(s, seed=0).execute(f"(pick-vkc ball_1 {task.initial['ball_1']} vkc)", evaluations=20_000,
                                              strict=False)
    return task.objects[0].grasp, candidates, res


def test_a_pinned_grasp_is_the_only_candidate_and_reads_back():
    task = _from_below(with_robot(rearrange(1, seed=2, robot=ROBOT), ROBOT), pin=True)
    with MotionSession(task) as s:
        assert grasp_candidates(s, task.objects[0]) == [task.objects[0].grasp]
    g = task.objects[0].grasp
    assert Grasp.from_value(g.to_dict(), "grasp") == g and g.to_dict()["pin"] is True
    assert "pin" not in dataclasses.replace(g, pin=False).to_dict()


def test_a_pin_that_is_not_a_boolean_is_refused_in_one_line():
    with pytest.raises(TaskSpecError, match=r"grasp\.pin: expected true or false, got 'yes'"):
        Grasp.from_value({"link": "cube_link", "pin": "yes"}, "grasp")


@pytest.mark.slow
def test_unpinned_the_pick_takes_another_candidate_and_pinned_it_fails_naming_the_grasp():
    written, candidates, res = _pick(pin=False)
    assert res.success, res.reason
    assert written not in candidates  # the grasp from below goes through the table: not tried
    written, candidates, res = _pick(pin=True)
    assert candidates == [written] and not res.success
    assert "\n" not in res.reason
    assert "its pinned grasp (link 'ball_1_cube_link' at (" in res.reason
