"""The hand's opening is measured between its pads, so the fingers close on what they grasp: the PR2's
fingertip frames are 8.3 cm apart at its open hand, its pads 5.2 cm; a task laid out for the frames'
spread put a 6 cm cube inside the fingers before they closed, and the closing found it touching at once."""

from __future__ import annotations

import numpy as np
import pytest
from robot_texts import needs_erd

from vkc_up.robots import load_robot
from vkc_up.robots.hand import links_moved_by


def _origin_spread(robot) -> float:
    poses = robot.tree.fk({**robot.home, **robot.held, **robot.hand.open})
    tcp = poses[robot.ee_link] @ robot.tool.tcp
    axis = tcp[:3, :3] @ np.asarray(robot.tool.closing, float)
    along = [axis @ (poses[n][:3, 3] - tcp[:3, 3]) for n in links_moved_by(robot.tree, robot.hand.joints)]
    return float(max(along) - min(along))


@needs_erd
def test_the_pr2_opening_is_between_its_pads_not_its_finger_frames():
    robot = load_robot("erd_pr2")
    assert _origin_spread(robot) == pytest.approx(0.083, abs=1e-3)
    assert robot.hand.width == pytest.approx(0.052)


def test_parallel_fingers_keep_their_opening():
    assert load_robot("panda").hand.width == pytest.approx(0.08)


def _finger_path(run, joint: str) -> np.ndarray:
    return np.concatenate([seg.trajectory.q[:, list(seg.trajectory.joint_names).index(joint)]
                           for seg in run.segments if joint in seg.trajectory.joint_names])


@needs_erd
@pytest.mark.slow
@pytest.mark.parametrize("task, objects", [("rearrange", 2), ("drawer", None)])  # 2: one cube moves
def test_the_pr2_fingers_close_on_the_cube_and_the_handle(task, objects):
    from vkc_up.pipeline import run_task

    run = run_task(task, objects=objects, robot="erd_pr2", seed=0, out=None, render=False)
    assert run.success and run.segments, run.reason
    robot = load_robot("erd_pr2")
    (joint,) = robot.hand.joints
    q = _finger_path(run, joint)
    opened, closed = robot.hand.open[joint], robot.hand.closed[joint]
    # the fingers closed (well short of open) and stopped on the object (well short of closed)
    assert closed + 0.05 < q.min() < opened - 0.05
