"""The door task pushed all the way open (1.5 rad) with both motion back-ends from one fixed start.

The robot has to take its base into the 1.1 m doorway while the hand stays on the handle: the door
task's box footprint (``robot.params = {"collision": "box"}``) and the guided closed-chain look-ahead
make that possible. Every returned path is re-checked in a freshly built scene: collision-free at
1 cm / 0.01 rad steps, and the door's base within 5 mm / 0.05 rad of its pose along the opening.
"""

from __future__ import annotations

import numpy as np
import pytest
from stage_paths import closed_chain_stage, recheck_after_release

from vkc_up.motion.budget import MotionBudget
from vkc_up.scene.generators import door
from vkc_up.motion.actions import MotionOptions
from vkc_up.motion.session import MotionSession
from vkc_up.motion.trajopt.backend import make_runner

START = (2.28, 0.29, 0.0)
PLAN = ["(pick-vkc door_north door_north_closed vkc)", "(place-vkc door_north door_north_opened vkc)"]



@pytest.mark.slow
@pytest.mark.parametrize("motion", ["rrt", "trajopt"])
def test_door_opens_to_1_5_rad(motion, recheck_opening):
    task = door()
    with MotionSession(task, base=START) as s:
        runner = make_runner(s, motion, MotionOptions(budget=MotionBudget(evaluations=720_000), strict=False), seed=3)
        pick, place = runner.execute_plan(PLAN)
        assert pick.success and place.success, (pick.reason, place.reason)
        assert s.state().object_joints["door_north"]["door_north_door_joint"] == pytest.approx(1.5, abs=1e-2)
        assert s.state().held == []
        # the place is staged: the closed-chain operate (the one stage whose chain holds the door's
        # joint) opens the door, then the hand lets go and retreats
        operate = closed_chain_stage(place, task.objects[0])
        assert operate.stage == "operate"
        assert operate.object_path["door_north/door_north_door_joint"][-1] == pytest.approx(1.5, abs=1e-2)
        # the base went through the doorway (x = 5) along it while the hand held the handle
        bx, by = operate.robot_path["base_x"], operate.robot_path["base_y"]
        assert bx[0] < 4.6 and bx[-1] > 5.0
        assert np.all((by > 0.2) & (by < 0.9))
    recheck_opening(task, pick, operate, base=START)
    recheck_after_release(task, pick, place, base=START)


def test_cylinder_base_cannot_stand_in_the_doorway_where_the_box_can():
    """The reason for the box: with the door at 1.3 rad a base centred in the doorway (x = 5,
    y = 0.4, aligned) collides as the authors' r 0.5 cylinder, not as the box."""
    import dataclasses

    for coll, free in (("cylinder", False), ("box", True)):
        task = door()
        task.robot = dataclasses.replace(task.robot, params={"collision": coll})
        with MotionSession(task, base=(5.0, 0.4, 0.0)) as s:
            s.world.set_q(s.world.body("door_north"), {"door_north_door_joint": 1.3})
            assert (not s.world.in_collision()) is free, coll


def test_unknown_robot_collision_variant_is_a_motion_error():
    import dataclasses

    from vkc_up.errors import MotionError

    task = door()
    task.robot = dataclasses.replace(task.robot, params={"collision": "sphere"})
    with pytest.raises(MotionError, match="robot.*collision"):
        MotionSession(task)
