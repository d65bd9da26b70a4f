"""Tool use in the pipeline: the cube picked *through* the stick, then pushed out from under the
table with z, roll and pitch held (vkc_up.motion.kinds.push), checked on the real arena scene."""

from __future__ import annotations

import numpy as np
import pytest

import vkc_up
from vkc_up.motion.actions import ActionRunner, MotionOptions
from vkc_up.motion.ik import quat_to_matrix
from vkc_up.motion.session import MotionSession
from vkc_up.motion.kinds.push import PushedPlaceVkc, held_through_tool
from vkc_up.pipeline import ActionRecord, PipelineOptions, plan_motions, world_options

pytestmark = pytest.mark.slow  # motion planning on the arena


@pytest.fixture(scope="module")
def arena_after_push():
    task = vkc_up.get_task("arena")
    plan = vkc_up.plan(task).plan[:3]
    opts = PipelineOptions()
    s = MotionSession(task, world_options=world_options(opts))
    runner = ActionRunner(s, MotionOptions(strict=False), seed=0)
    recs = [ActionRecord(i + 1, a) for i, a in enumerate(plan)]
    results = plan_motions(runner, recs, opts)
    yield task, s, recs, results
    s.close()


def test_cube_is_picked_through_the_stick_and_pushed(arena_after_push):
    task, s, recs, results = arena_after_push
    assert [r.status for r in recs] == ["planned"] * 3, [r.reason for r in recs]
    assert [r.kind for r in recs] == ["pick", "pick", "place-pushed"]
    assert results[1].state_after.held == ["stick0", "marker0"]  # the cube hangs from the stick
    # after the push the cube lies at loc_on_ground (x, y), on the floor, upright; the stick is held
    assert s.vkc.attached == ["stick0"]
    (x, y, z), quat = s.state().object_poses["marker0"]
    goal = task.place("loc_on_ground").pose.xyz
    assert abs(x - goal[0]) < 2e-3 and abs(y - goal[1]) < 2e-3 and abs(z - 0.1) < 5e-3
    assert quat_to_matrix(quat)[2, 2] > np.cos(0.02)


def test_push_path_keeps_the_cube_on_the_floor(arena_after_push):
    """Replay the pushed path on a chain that holds stick and cube again: z, roll, pitch held."""
    task, _, _, results = arena_after_push
    s2 = MotionSession(task, world_options=world_options(PipelineOptions()))
    try:
        for res in results[:2]:  # mirror the two picks: configuration, then attach
            s2.set_q(dict(zip(res.joint_names, res.path[-1])))
            s2.allow_grasp(res.state_after.held[-1])
            s2.attach(res.state_after.held[-1])
        assert held_through_tool(s2, "marker0") == "stick0"
        push = results[2]
        zs, tilt = [], []
        for a, b in zip(push.path[:-1], push.path[1:]):
            for f in np.linspace(0.0, 1.0, 5):
                s2.world.set_q_array(s2.body, push.joint_names, a + f * (b - a))
                p, q = s2.world.link_pose(s2.body, "marker0_base_link")
                zs.append(p[2])
                tilt.append(np.arccos(min(1.0, quat_to_matrix(q)[2, 2])))
        assert max(abs(z - 0.1) for z in zs) < 0.006 and max(tilt) < 0.025
        assert push.base_cost > 1.5  # the base drives the cube out (2.5 m), the arm barely moves
    finally:
        s2.close()


def test_the_push_kind_takes_only_the_place_through_a_tool(arena_after_push):
    _, s, _, _ = arena_after_push
    runner = ActionRunner(s, MotionOptions(strict=False), seed=1)
    # the stick is no pushed object, and a pick is no place
    assert not isinstance(runner.kind_for("(place-vkc stick0 loc_on_table1 vkc)"), PushedPlaceVkc)
    assert not isinstance(runner.kind_for("(pick-vkc marker0 loc_on_ground vkc)"), PushedPlaceVkc)
