"""The grasp stages (vkc_up.motion.kinds.grasp_stages): pre-grasp, approach, grasp, lift; transfer,
lower, release, retreat.

On a one-cube rearrangement with the shipped ``panda``: the pick's approach stage is a straight line
along the hand's approach axis, its lift a straight line up with the cube held (so the place starts
with the cube off the table and needs no lift of its own), the place's lowering a straight line down, and the retreat after the
release a stage of its own, on the chain without the cube, that takes the hand straight back; after it
the grasp allowance is gone and the scene is collision-free, so the next action starts clear of the cube
just released. Without the stages none of this holds (one stage, no retreat, the allowance kept).
"""

from __future__ import annotations

import numpy as np
import pytest
from stage_paths import assert_straight, link_positions

from vkc_up.motion.actions import ActionRunner
from vkc_up.motion.kinds.fingers import finger_joints
from vkc_up.motion.kinds.grasp_stages import DEFAULT_STAGES, approach_axis
from vkc_up.motion.session import MotionSession
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.scene.generators import rearrange

ROBOT = "panda"


def _task():
    task = with_robot(rearrange(1, seed=2, robot=ROBOT), ROBOT)  # the cube moves: table_1 -> table_2
    return task, task.initial["ball_1"], next(p.name for p in task.places if p.name != task.initial["ball_1"])


def _stage(result, name):
    return next(st for st in result.stages if st.stage == name)


@pytest.fixture(scope="module")
def staged():
    task, a, b = _task()
    s = MotionSession(task)
    runner = ActionRunner(s, seed=0)
    pick = runner.execute(f"(pick-vkc ball_1 {a} vkc)")
    axis_at_grasp = approach_axis(s)
    place = runner.execute(f"(place-vkc ball_1 {b} vkc)")
    yield s, pick, place, axis_at_grasp
    s.close()


@pytest.mark.slow
def test_the_pick_ends_with_a_straight_approach_along_the_approach_axis(staged):
    s, pick, _, axis = staged
    assert pick.success, pick.reason
    assert [st.stage for st in pick.stages] == ["pre-grasp", "approach", "grasp", "lift"]  # the panda's fingers close
    assert pick.stages[0].state_after.held == [] and pick.stages[1].state_after.held == ["ball_1"]
    tcp = link_positions(s, _stage(pick, "approach"), s.ee_link)
    assert_straight(tcp, axis, DEFAULT_STAGES.approach)


@pytest.mark.slow
def test_the_pick_ends_lifting_the_cube_straight_up(staged):
    s, pick, _, _ = staged
    assert pick.success, pick.reason
    lift = _stage(pick, "lift")
    assert lift.state_after.held == ["ball_1"] and pick.stages[-1] is lift
    # the hand, its orientation kept, goes straight up with the cube
    assert_straight(link_positions(s, lift, s.ee_link), np.array([0.0, 0.0, 1.0]), DEFAULT_STAGES.lift)
    assert lift.state_after.object_poses["ball_1"][0][2] == pytest.approx(
        _stage(pick, "grasp").state_after.object_poses["ball_1"][0][2] + DEFAULT_STAGES.lift, abs=2e-3)


@pytest.mark.slow
def test_the_place_lowers_straight_then_retreats_straight_on_its_own_chain(staged):
    s, _, place, _ = staged
    assert place.success, place.reason
    assert [st.stage for st in place.stages] == ["transfer", "lower", "release", "retreat"]  # lifted at its pick
    lower, retreat = _stage(place, "lower"), _stage(place, "retreat")
    assert lower.state_after.held == [] and retreat.state_after.held == []
    # the lowering: the hand goes straight down onto the place, the cube in the chain
    assert_straight(link_positions(s, lower, s.ee_link), np.array([0.0, 0.0, -1.0]), DEFAULT_STAGES.lower)
    # the retreat runs on the chain without the cube: the cube stays where it was released
    assert np.allclose(lower.state_after.object_poses["ball_1"][0], retreat.state_after.object_poses["ball_1"][0],
                       atol=1e-9)
    assert retreat.ends_grasp
    q = s.vkc.q
    s.set_q(dict(zip(retreat.joint_names, retreat.path[0])))
    back = -approach_axis(s)
    s.set_q(q)
    assert_straight(link_positions(s, retreat, s.ee_link), back, DEFAULT_STAGES.retreat)


@pytest.mark.slow
def test_after_the_retreat_no_grasp_contact_is_allowed_and_nothing_touches(staged):
    s, _, place, _ = staged
    assert place.success, place.reason
    assert [k for k, why in s.world.acm.disabled.items() if why == "grasp"] == []
    assert s.world.contacts() == []


@pytest.mark.slow
@pytest.mark.parametrize("encoding,motion", [("vkc", "rrt"), ("conventional", "rrt"), ("vkc", "trajopt")])
def test_the_replayed_run_has_its_stages_as_segments_and_no_contact(encoding, motion):
    from vkc_up.pipeline import run_task

    task, _, _ = _task()
    run = run_task(task, encoding=encoding, motion=motion, seed=0, render=False)
    assert run.success, run.reason
    assert all(a.replay_collisions == 0 and a.verified for a in run.actions)
    assert any(a.action.startswith("(place") for a in run.actions)
    # a segment per stage: pick 3 (pre-grasp, approach, lift), place 3 (transfer, lower, retreat)
    assert len(run.segments) > len(run.actions) + 3


@pytest.mark.slow
def test_a_held_cube_set_down_again_is_lifted_before_its_place():
    task, a, b = _task()
    with MotionSession(task) as s:
        runner = ActionRunner(s, seed=0)
        pick = runner.execute(f"(pick-vkc ball_1 {a} vkc)")
        assert pick.success, pick.reason
        approach = _stage(pick, "approach")  # back where the cube rests on the table, still held
        s.set_q({n: v for n, v in zip(approach.joint_names, approach.path[-1]) if n not in finger_joints(s)})
        place = runner.execute(f"(place-vkc ball_1 {b} vkc)")
        assert place.success, place.reason
        assert [st.stage for st in place.stages] == ["lift", "transfer", "lower", "release", "retreat"]
        assert_straight(link_positions(s, place.stages[0], s.ee_link), np.array([0.0, 0.0, 1.0]),
                        DEFAULT_STAGES.lift)
