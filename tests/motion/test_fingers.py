"""The fingers close on the grasped object and open at the release (vkc_up.motion.kinds.fingers).

With the shipped ``panda`` on a one-cube rearrangement: the pick's ``grasp`` stage moves the gripper
joint from open towards closed and stops where the fingers reach the cube's faces (no deeper than the
contact tolerance; closing 2 mm further goes into the cube), the cube is carried with the fingers there,
and the place's ``release`` opens them before the retreat. The finger joint is a column of the timed
trajectory (trajectory.csv), moving in the grasp and release segments only. A robot whose hand has no
gripper joint (``husky_ur5e``) has no finger stages. Without the finger stages the joint stays open all
through and none of this holds.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from vkc_up.motion.actions import ActionRunner
from vkc_up.motion.kinds.fingers import CONTACT_TOL, closing_values, finger_joints
from vkc_up.motion.session import MotionSession
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.robots import load_robot
from vkc_up.scene.generators import drawer, rearrange

ROBOT = "panda"
FINGER = "panda_finger_joint1"


def _task():
    task = with_robot(rearrange(1, seed=2, robot=ROBOT), ROBOT)
    return task, task.initial["ball_1"], next(p.name for p in task.places if p.name != task.initial["ball_1"])


def _finger_contacts(s, value):
    """The finger links' contacts deeper than the tolerance at the finger joint ``value``, the grasp
    allowance lifted."""
    saved_q, saved_acm = s.vkc.q, s.world.acm.copy()
    s.world.acm.remove_reason("grasp")
    s.world.refresh()
    try:
        s.set_q({FINGER: value})
        fingers = {"panda_leftfinger", "panda_rightfinger"}
        return [c for c in s.world.contacts(margin=-CONTACT_TOL) if {c.a.link, c.b.link} & fingers]
    finally:
        s.restore_acm(saved_acm)
        s.set_q(saved_q)


@pytest.fixture(scope="module")
def grasped():
    task, a, b = _task()
    s = MotionSession(task)
    runner = ActionRunner(s, seed=0)
    pick = runner.execute(f"(pick-vkc ball_1 {a} vkc)")
    closed_at = s.vkc.q[FINGER]
    touching = (_finger_contacts(s, closed_at), _finger_contacts(s, closed_at - 0.002))
    place = runner.execute(f"(place-vkc ball_1 {b} vkc)")
    yield s, pick, place, closed_at, touching
    s.close()


@pytest.mark.slow
def test_the_fingers_close_until_they_reach_the_cube_not_to_the_closed_value(grasped):
    s, pick, _, closed_at, (at, deeper) = grasped
    assert pick.success, pick.reason
    hand = s.robot.hand
    assert [st.stage for st in pick.stages] == ["pre-grasp", "approach", "grasp", "lift"]
    grasp = pick.stages[2]
    col = grasp.joint_names.index(FINGER)
    assert grasp.path[0, col] == pytest.approx(hand.open[FINGER])
    assert grasp.path[-1, col] == pytest.approx(closed_at)
    assert hand.closed[FINGER] + 0.01 < closed_at < hand.open[FINGER] - 0.005  # on the 6 cm cube's faces
    assert at == [] and deeper  # at the surface: 2 mm further in is inside the cube


@pytest.mark.slow
def test_the_cube_is_carried_with_the_fingers_closed_and_released_open(grasped):
    s, pick, place, closed_at, _ = grasped
    assert place.success, place.reason
    names = [st.stage for st in place.stages]
    assert names == ["transfer", "lower", "release", "retreat"]
    for st in [pick.stages[-1], *place.stages[:2]]:  # the transport: lift, transfer, lower, fingers closed
        assert np.allclose(st.path[:, st.joint_names.index(FINGER)], closed_at)
    release, retreat = place.stages[2], place.stages[3]
    assert release.path[-1, release.joint_names.index(FINGER)] == pytest.approx(s.robot.hand.open[FINGER])
    assert np.allclose(retreat.path[:, retreat.joint_names.index(FINGER)], s.robot.hand.open[FINGER])
    assert s.world.contacts() == []


def test_a_hand_without_gripper_joints_has_no_fingers_to_close():
    with MotionSession(drawer()) as s:  # husky_ur5e: its fingers are fixed links
        assert finger_joints(s) == [] and closing_values(s) == {}


@pytest.mark.slow
def test_the_finger_joint_is_a_trajectory_column_moving_at_grasp_and_release(tmp_path):
    from vkc_up.pipeline import run_task

    task, _, _ = _task()
    run = run_task(task, seed=0, out=tmp_path / "out", render=False)
    assert run.success, run.reason
    with open(tmp_path / "out" / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    values = np.array([float(r[f"q:{FINGER}"]) for r in rows])
    opened = load_robot(ROBOT).hand.open[FINGER]
    assert values[0] == pytest.approx(opened) and values[-1] == pytest.approx(opened)
    assert values.min() < opened - 0.005  # closed on the cube in between
    assert "q:panda_finger_joint2" in rows[0]  # the mimic finger beside its driver
