"""The grasp stages (vkc_up.motion.grasp_stages): approach, grasp, lift; lower, release, retreat.

On a one-cube rearrangement with the shipped ``panda``: the pick's path ends with a straight
approach along the hand's approach axis, the place's with a straight lowering, and the retreat after
the release is a motion of its own that takes the hand straight back; after it the grasp allowance is
gone and the scene is collision-free, so the next action starts clear of the cube just released.
"""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.motion.actions import ActionRunner
from vkc_up.motion.grasp_stages import DEFAULT_STAGES, approach_axis
from vkc_up.motion.session import MotionSession
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.scene.generators import rearrange

ROBOT = "panda"


def _task():
    task = with_robot(rearrange(1, seed=2, robot=ROBOT), ROBOT)  # the cube moves: table_1 -> table_2
    return task, task.initial["ball_1"], next(p.name for p in task.places if p.name != task.initial["ball_1"])


def _link_positions(s, result, link):
    """World positions of ``link`` along a result's path (on the session's chain as it is now)."""
    saved = s.vkc.q
    out = []
    for row in result.path:
        s.set_q({n: v for n, v in zip(result.joint_names, row) if n in s.vkc.joint_names})
        out.append(np.asarray(s.world.link_pose(s.body, link)[0]))
    s.set_q(saved)
    return np.array(out)


def _straight_tail(points, n, direction, length):
    """The last ``n`` points run along ``direction`` for ``length`` (1 mm off the line at most)."""
    tail = points[-n:]
    d = tail[-1] - tail[0]
    assert np.linalg.norm(d) == pytest.approx(length, abs=2e-3)
    assert float(d @ direction) / np.linalg.norm(d) > 0.999
    off = (tail - tail[0]) - np.outer((tail - tail[0]) @ direction, direction)
    assert np.max(np.linalg.norm(off, axis=1)) < 1e-3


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
    n = pick.details["approach_waypoints"]
    assert n >= 2
    # the cube is attached now: the end-effector link is still in the chain, the path's joints too
    tcp = _link_positions(s, pick, s.ee_link)
    _straight_tail(tcp, n, axis, DEFAULT_STAGES.approach)


@pytest.mark.slow
def test_the_place_lowers_straight_then_retreats_straight_on_its_own_chain(staged):
    s, _, place, _ = staged
    assert place.success, place.reason
    assert place.state_after.held == []
    # the lowering: the hand goes straight down onto the place (the cube is no longer in the chain,
    # the hand's frame moves as the cube did)
    ee_place = _link_positions(s, place, s.ee_link)
    _straight_tail(ee_place, place.details["lower_waypoints"], np.array([0.0, 0.0, -1.0]), DEFAULT_STAGES.lower)
    assert place.follow is not None and place.follow.kind == "retreat"
    # the retreat's chain holds nothing: the cube stays where it was released
    assert place.follow.state_after.held == []
    cube_at_release = np.asarray(place.state_after.object_poses["ball_1"][0])
    cube_after = np.asarray(place.follow.state_after.object_poses["ball_1"][0])
    assert np.allclose(cube_at_release, cube_after, atol=1e-9)
    ee = _link_positions(s, place.follow, s.ee_link)
    s_q = s.vkc.q
    s.set_q(dict(zip(place.follow.joint_names, place.follow.path[0])))
    back = -approach_axis(s)
    s.set_q(s_q)
    _straight_tail(ee, len(ee), back, DEFAULT_STAGES.retreat)


@pytest.mark.slow
def test_after_the_retreat_no_grasp_contact_is_allowed_and_nothing_touches(staged):
    s, _, place, _ = staged
    assert place.success, place.reason
    assert [k for k, why in s.world.acm.disabled.items() if why == "grasp"] == []
    assert s.world.contacts() == []


@pytest.mark.slow
@pytest.mark.parametrize("encoding,motion", [("vkc", "rrt"), ("conventional", "rrt"), ("vkc", "trajopt")])
def test_the_replayed_run_has_a_retreat_segment_and_no_contact(encoding, motion):
    from vkc_up.pipeline import run_task

    task, _, _ = _task()
    run = run_task(task, encoding=encoding, motion=motion, seed=0, render=False)
    assert run.success, run.reason
    assert all(a.replay_collisions == 0 and a.verified for a in run.actions)
    places = [a for a in run.actions if a.action.startswith("(place")]
    assert places
    # one timed segment per action, and one more per place: its retreat after the release
    assert len(run.segments) == len(run.actions) + len(places)
