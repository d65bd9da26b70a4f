"""Tests of the conventional kinds (vkc_up.motion.kinds: move, pick, place, open, close; base and
arm planned apart) and of the rigid pick/place and goto instantiation on the arena task."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vkc_up.motion.budget import MotionBudget
from vkc_up.scene.generators import arena, door
from vkc_up.errors import MotionError
from vkc_up.motion.actions import ActionRunner, MotionOptions
from vkc_up.motion.kinds.handoff import ArmPlan
from vkc_up.motion.ik import IKOptions, IKTarget, link_pose_error, solve_ik
from vkc_up.motion.session import MotionSession
from vkc_up.motion.world import dense_path_contacts
from vkc_up.scene.spec import BasePose, RobotConfig


def _door(value):
    task = door()
    d = task.objects[0]
    states = tuple(dataclasses.replace(st, value=value) if st.name == "opened" else st
                   for st in d.states)
    return dataclasses.replace(task, objects=(dataclasses.replace(d, states=states),))


def _spec_base_grasp(s, runner, state: str) -> dict[str, float]:
    """The whole-body grasp configuration at the task's base pose for ``state``: the base there,
    the arm by verified IK with a fixed number of seeds (no wall-clock budget)."""
    obj = s.object_spec("door_north")
    b = obj.state(state).base
    base = dict(zip(s.base_joints, (b.x, b.y, b.yaw)))
    saved = s.world.get_q(s.body)
    acm = s.allow_grasp(obj.name)
    try:
        s.world.set_q(s.body, base)
        xyz, quat = runner.context().grasp_target(obj)
        r = solve_ik(s.world, s.body, s.arm_joints, IKTarget(s.ee_link, xyz, quat),
                     rng=np.random.default_rng(0), options=IKOptions(restarts=200))
    finally:
        s.restore_acm(acm)
        s.world.set_q(s.body, saved)
    assert r.success, r.reason
    return {**base, **r.q}


@pytest.mark.slow
def test_conventional_move_then_open_with_fixed_base():
    """The conventional ``move`` drives to a pre-sampled base pose (here the task's own, with its
    arm grasp), and the ``open`` after it moves the arm alone, the base where ``move`` left it."""
    task = _door(0.25)
    with MotionSession(task) as s:
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=360_000)), seed=1)
        q = _spec_base_grasp(s, runner, "closed")
        runner.handoff.baseline.presampled = {"base_door_north_closed": [ArmPlan(q, ())]}
        move = runner.execute("(move base_start base_door_north_closed)")
        assert move.success and move.kind == "move-base"
        arm_cols = [move.joint_names.index(n) for n in s.arm_joints]
        assert np.ptp(move.path[:, arm_cols], axis=0).max() == 0.0  # the arm did not move
        base_after = s.state().base
        op = runner.execute("(open door_north door_north_closed door_north_opened "
                            "base_door_north_closed)")
        assert op.success, op.reason
        assert s.state().base == pytest.approx(base_after)  # the base stayed where move left it
        assert s.state().object_joints["door_north"]["door_north_door_joint"] == pytest.approx(0.25)
        base_cols = [op.joint_names.index(n) for n in s.base_joints]
        assert np.ptp(op.path[:, base_cols], axis=0).max() < 1e-9
        assert op.max_grasp_error[0] < 0.005 and op.max_grasp_error[1] < 0.05


def test_conventional_bad_input():
    with MotionSession(_door(0.3)) as s:
        runner = ActionRunner(s)
        with pytest.raises(MotionError, match="not a base symbol"):
            runner.execute("(move base_start door_north_closed)")
        with pytest.raises(MotionError, match="is articulated"):
            runner.execute("(pick door_north door_north_closed base_door_north_closed)")
        with pytest.raises(MotionError, match="not held"):
            runner.execute("(place door_north door_north_opened base_door_north_closed)")


def test_rigid_pick_and_place_on_the_extended_chain():
    task = arena()
    with MotionSession(task, base=(1.2, 1.0, 0.0)) as s:
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=720_000)), seed=2)
        pick = runner.execute("(pick-vkc stick0 loc_on_table1 vkc)")
        assert pick.success and s.vkc.attached == ["stick0"]
        # the held stick now moves with the chain: its tip is the stick's base link
        assert s.vkc.tip_link == "stick0_base_link"
        place = runner.execute("(place-vkc stick0 loc_on_table1 vkc)")
        assert place.success, place.reason
        assert s.vkc.attached == []
        want = task.place("loc_on_table1").pose
        pe, re = link_pose_error(s.world, s.world.body("stick0"), "stick0_base_link", want.xyz,
                                 want.quat)
        assert pe <= 2e-3 and re <= 0.02  # IK tolerance (1 mm / 0.01 rad) + float32 frames
        assert dense_path_contacts(s.world, s.body, place.joint_names, place.path) == []


def test_goto_named_configuration():
    task = door()
    robot = dataclasses.replace(task.robot, configs={"mid": RobotConfig(BasePose(2.5, -1.0, 0.5), {})})
    task = dataclasses.replace(task, robot=robot)
    with MotionSession(task) as s:
        res = ActionRunner(s, seed=0).execute("(goto-vkc vkc start mid)")
        assert res.success
        assert s.state().base == pytest.approx((2.5, -1.0, 0.5))
        assert res.base_cost == pytest.approx(0.5 + 1.5, rel=0.5)
        with pytest.raises(MotionError, match="no robot configuration 'nowhere'"):
            ActionRunner(s).execute("(goto-vkc vkc mid nowhere)")
