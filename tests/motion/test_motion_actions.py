"""End-to-end tests of vkc_up.motion.actions on the drawer and door tasks, and the bad-input paths.

Every returned path is re-checked by an independent pass in a freshly built scene: collision-free at
1 cm / 0.01 rad steps, and for the articulated phase the object's base stays within 5 mm / 0.05 rad.
"""

from __future__ import annotations

import dataclasses

import pytest
from stage_paths import closed_chain_stage, recheck_after_release

from vkc_up.motion.budget import MotionBudget
from vkc_up.scene.generators import door, drawer
from vkc_up.errors import MotionError
from vkc_up.motion.actions import ActionRunner, MotionOptions, parse_action
from vkc_up.motion.results import FailureCause
from vkc_up.motion.session import MotionSession
from vkc_up.scene.spec import BasePose, Pose, RobotConfig


def door_partly():
    """The door task with the door opened to 0.6 rad, without a pre-sampled base for that value
    (the full 1.5 rad opening is tested in test_motion_door.py)."""
    task = door()
    d = task.objects[0]
    states = tuple(dataclasses.replace(st, value=0.6, base=None) if st.name == "opened" else st
                   for st in d.states)
    return dataclasses.replace(task, objects=(dataclasses.replace(d, states=states),))


def _plan(task):
    o = task.objects[0].name
    return [f"(pick-vkc {o} {o}_closed vkc)", f"(place-vkc {o} {o}_opened vkc)"]



@pytest.mark.slow
@pytest.mark.parametrize("gen", [drawer, door_partly], ids=["drawer", "door"])
def test_reach_and_open_is_dense_collision_free_with_closed_chain(gen, recheck_opening):
    task = gen()
    with MotionSession(task) as s:
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=720_000)), seed=0)
        results = runner.execute_plan(_plan(task))
        assert [r.success for r in results] == [True, True], [r.reason for r in results]
        pick, place = results
        obj = task.objects[0]
        # the pick is one path over the robot's joints (pre-grasp, straight approach: joined)
        assert [st.stage for st in pick.stages][:2] == ["pre-grasp", "approach"]
        assert all(st.joint_names == pick.joint_names for st in pick.stages)
        assert len(pick.path) == sum(len(st.path) for st in pick.stages) - len(pick.stages) + 1
        # the place: the closed-chain operate (the stage whose chain holds the object's joint),
        # then the release and the retreat, off the chain
        operate = closed_chain_stage(place, obj)
        assert operate.stage == "operate" and place.stages[0] is operate
        # goal reached, object released, costs recorded
        opened = obj.state("opened").value
        assert s.state().object_joints[obj.name][obj.joint] == pytest.approx(opened, abs=1e-6)
        assert s.state().held == [] and operate.state_after.held == []
        assert operate.object_path[f"{obj.name}/{obj.joint}"][-1] == pytest.approx(opened, abs=1e-6)
        assert pick.base_cost > 0 and pick.arm_cost > 0
        assert set(pick.robot_path) >= {"base_x", "base_y", "base_yaw", "ur_arm_elbow_joint"}
        assert operate.max_grasp_error[0] < 0.005 and operate.max_grasp_error[1] < 0.05
        assert place.max_grasp_error == operate.max_grasp_error
    recheck_opening(task, pick, operate)
    recheck_after_release(task, pick, place)


@pytest.fixture
def drawer_scene():
    task = drawer()
    s = MotionSession(task)
    yield task, s
    s.close()


def _snapshot(s):
    return s.state().to_dict(), s.world.save(), dict(s.world.acm.disabled)


def test_object_not_in_scene(drawer_scene):
    task, s = drawer_scene
    before = _snapshot(s)
    with pytest.raises(MotionError, match=r"\(pick-vkc ghost .*object 'ghost' is not in the scene"):
        ActionRunner(s).execute("(pick-vkc ghost ghost_closed vkc)")
    assert _snapshot(s) == before


def test_place_object_not_held(drawer_scene):
    task, s = drawer_scene
    before = _snapshot(s)
    with pytest.raises(MotionError, match=r"place-vkc drawer0.*'drawer0' is not held"):
        ActionRunner(s).execute("(place-vkc drawer0 drawer0_opened vkc)")
    assert _snapshot(s) == before


def test_unreachable_grasp_5m_above_floor():
    task = drawer()
    d = task.objects[0]
    high = dataclasses.replace(d, pose=Pose((4.0, 2.5, 5.0), d.pose.quat))
    task = dataclasses.replace(task, objects=(high,))
    with MotionSession(task) as s:
        before = _snapshot(s)
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=12_000), lookahead=False))
        with pytest.raises(MotionError, match=r"\(pick-vkc drawer0 drawer0_closed vkc\): pre-grasp: 'drawer0': no IK"):
            runner.execute("(pick-vkc drawer0 drawer0_closed vkc)")
        assert _snapshot(s) == before
        res = runner.execute("(pick-vkc drawer0 drawer0_closed vkc)", strict=False)
        assert not res.success and res.cause is FailureCause.IK_UNREACHABLE
        assert res.reason.startswith("pre-grasp: 'drawer0': no IK") and _snapshot(s) == before


def test_goal_in_collision():
    task = drawer()
    robot = dataclasses.replace(task.robot, configs={
        "in_table": RobotConfig(BasePose(1.0, 2.5, 0.0), {})})  # base inside table0
    task = dataclasses.replace(task, robot=robot)
    with MotionSession(task) as s:
        before = _snapshot(s)
        with pytest.raises(MotionError, match=r"goto-vkc vkc start in_table\): goal in collision"):
            ActionRunner(s).execute("(goto-vkc vkc start in_table)")
        assert _snapshot(s) == before


def test_start_in_collision():
    task = drawer()
    with MotionSession(task, base=(1.0, 2.5, 0.0)) as s:  # the robot starts inside table0
        assert s.world.in_collision()
        before = _snapshot(s)
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=18_000), lookahead=False))
        with pytest.raises(MotionError, match=r"pick-vkc drawer0 .*start in collision"):
            runner.execute("(pick-vkc drawer0 drawer0_closed vkc)")
        assert _snapshot(s) == before
        res = runner.execute("(pick-vkc drawer0 drawer0_closed vkc)", strict=False)
        assert not res.success and res.cause is FailureCause.START_IN_COLLISION
        assert "start in collision" in res.reason and _snapshot(s) == before


def test_non_strict_returns_failure_and_parse_errors(drawer_scene):
    task, s = drawer_scene
    with pytest.raises(MotionError, match="cannot read action"):
        parse_action("pick((")
    with pytest.raises(MotionError, match="unknown action 'fly'"):
        ActionRunner(s).execute("(fly drawer0)")
    assert parse_action("(PICK-VKC drawer0 s vkc)") == ("pick-vkc", ["drawer0", "s", "vkc"])
