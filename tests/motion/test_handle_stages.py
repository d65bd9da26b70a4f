"""Grasp stages on handles (vkc_up.motion.kinds.grasp_stages): the drawer and the door are grasped by
a pre-grasp and a straight approach along the handle grasp's approach axis, opened, let go and left
by a straight retreat that ends clear, in both encodings and with both motion back-ends.

Without the stages the pick is one free motion straight into the grasp, the place ends holding the
handle's allowance with the hand on it, and the conventional open is one reach + operate result.
"""

from __future__ import annotations

import pytest
from stage_paths import assert_straight, link_positions

from vkc_up.motion.actions import ActionRunner
from vkc_up.motion.kinds.grasp_stages import DEFAULT_STAGES, approach_axis
from vkc_up.motion.session import MotionSession
from vkc_up.scene.generators import drawer

PICK = "(pick-vkc drawer0 drawer0_closed vkc)"
PLACE = "(place-vkc drawer0 drawer0_opened vkc)"


@pytest.fixture(scope="module")
def opened():
    s = MotionSession(drawer())
    runner = ActionRunner(s, seed=0)
    pick = runner.execute(PICK, PLACE)
    axis = approach_axis(s)
    allowed = {k for k, why in s.world.acm.disabled.items() if why == "grasp"}
    hand, handle = set(s.robot_groups()), set(s.attach_group("drawer0"))
    place = runner.execute(PLACE)
    yield s, pick, place, axis, allowed, hand, handle
    s.close()


@pytest.mark.slow
def test_the_handle_pick_approaches_straight_along_the_grasp_axis(opened):
    s, pick, _, axis, allowed, hand, handle = opened
    assert pick.success, pick.reason
    assert [st.stage for st in pick.stages] == ["pre-grasp", "approach"]
    assert pick.stages[0].state_after.held == [] and pick.stages[1].state_after.held == ["drawer0"]
    assert pick.lines.approach_m == pytest.approx(DEFAULT_STAGES.approach)
    # measured on a scene where nothing is attached (the session's chain now holds the drawer)
    free = MotionSession(drawer())
    try:
        assert_straight(link_positions(free, pick.stages[1], free.ee_link, free.robot_joints), axis, DEFAULT_STAGES.approach)
    finally:
        free.close()
    # the allowance while the hand holds the handle: hand contact links against the handle's group
    assert allowed and all((a in hand and b in handle) or (b in hand and a in handle) for a, b in allowed)


@pytest.mark.slow
def test_the_open_releases_the_handle_and_retreats_straight_to_a_clear_pose(opened):
    s, _, place, _, _, _, _ = opened
    assert place.success, place.reason
    assert [st.stage for st in place.stages] == ["operate", "retreat"]
    operate, retreat = place.stages
    assert operate.state_after.held == [] and retreat.ends_grasp
    q = s.vkc.q
    s.set_q(dict(zip(retreat.joint_names, retreat.path[0])))
    back = -approach_axis(s)
    s.set_q(q)
    assert_straight(link_positions(s, retreat, s.ee_link, s.robot_joints), back, DEFAULT_STAGES.retreat)
    assert [k for k, why in s.world.acm.disabled.items() if why == "grasp"] == []
    assert s.world.contacts() == []


@pytest.mark.slow
@pytest.mark.parametrize("task,robot,encoding,motion,stages", [
    ("drawer", None, "vkc", "rrt", [2, 2]),
    ("door", None, "vkc", "trajopt", [2, 2]),
    # move; pre-grasp, approach, grasp (the fingers close), operate, release, retreat
    ("drawer", "panda", "conventional", "rrt", [1, 6]),
])
def test_the_replayed_handle_run_has_its_stages_and_no_contact_outside_the_grasp(task, robot, encoding, motion,
                                                                                 stages):
    from vkc_up.pipeline import run_task
    from vkc_up.pipeline.robot_swap import with_robot
    from vkc_up.scene import generators

    spec = getattr(generators, task)()
    run = run_task(with_robot(spec, robot) if robot else spec, encoding=encoding, motion=motion, seed=0,
                   render=False)
    assert run.success, run.reason
    # the replay counts every contact the grasp allowance (hand contact links x handle, from the
    # approach to the end of the retreat) does not cover
    assert all(a.replay_collisions == 0 and a.verified for a in run.actions)
    assert len(run.segments) == sum(stages)
