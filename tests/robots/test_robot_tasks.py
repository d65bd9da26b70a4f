"""Tasks with another robot: the swap carries grasps through the tool frames and the start posture to
the new robot's home; the drawer task, the door task and a 4-object rearrangement run to success with the
panda and the KUKA iiwa through the whole pipeline (motion, timing, verification, replay)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vkc_up.scene.generators import drawer, rearrange
from vkc_up.errors import RobotError, TaskSpecError
from vkc_up.kinematics import se3
from vkc_up.motion.budget import MotionBudget
from vkc_up.motion.session import MotionSession
from vkc_up.pipeline import run_task
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.robots import load_robot, task_robot

ROBOTS = ("panda", "kuka_iiwa")


def _tcp_in_attach(robot, grasp):
    """The TCP's pose in the attach link for an attach -> EE grasp of ``robot``."""
    return se3.pose_to_matrix(grasp.pose.xyz, grasp.pose.quat) @ robot.tool.tcp


@pytest.mark.parametrize("name", ROBOTS)
def test_swapped_grasps_put_the_tcp_where_the_husky_put_it(name):
    task = rearrange(2, seed=0)
    swapped = with_robot(task, name)
    husky, new = load_robot("husky_ur5e"), load_robot(name)
    assert swapped.robot.model == name and swapped.robot.arm == {}
    for before, after in zip(task.objects, swapped.objects):
        a, b = _tcp_in_attach(husky, before.grasp), _tcp_in_attach(new, after.grasp)
        assert np.allclose(a[:3, 3], b[:3, 3], atol=1e-9)  # same TCP point
        approach_husky = a[:3, :3] @ np.asarray(husky.tool.approach)
        approach_new = b[:3, :3] @ np.asarray(new.tool.approach)
        assert np.allclose(approach_husky, approach_new, atol=1e-9)  # same approach direction


def test_swapping_to_the_task_robot_changes_nothing():
    task = drawer()
    assert with_robot(task, "husky_ur5e") is task


def test_a_start_posture_away_from_home_of_joints_the_new_robot_lacks_is_an_error():
    task = drawer()
    bent = replace(task, robot=replace(task.robot, arm={"ur_arm_elbow_joint": -1.0}))
    with pytest.raises(TaskSpecError, match="ur_arm_elbow_joint.*panda"):
        with_robot(bent, "panda")
    at_home = replace(task, robot=replace(task.robot, arm=dict(load_robot("husky_ur5e").home)))
    assert with_robot(at_home, "panda").robot.arm == {}


def test_the_task_robot_is_a_name_a_variant_or_a_file(tmp_path):
    assert task_robot("husky_ur5e", {"collision": "box"}).name == "husky_ur5e_box"
    with pytest.raises(RobotError, match="select no shipped variant"):
        task_robot("husky_ur5e", {"collision": "hexagon"})
    path = tmp_path / "mine.yaml"
    path.write_text(open(load_robot("panda").source).read())  # its URDF reference is pybullet_data:
    task = with_robot(drawer(), path)
    with MotionSession(task) as s:
        assert s.ee_link == "panda_hand" and s.arm_joints == list(load_robot("panda").group)
        assert s.vkc.q["panda_joint4"] == pytest.approx(load_robot("panda").home["panda_joint4"])


def _assert_verified(run):
    assert run.success, run.reason
    for a in run.actions:
        assert a.status == "ok", (a.action, a.reason)
        assert a.verified, a.action
        assert a.replay_collisions == 0, (a.action, a.first_collision)


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_drawer_task_succeeds_with_another_robot(name):
    _assert_verified(run_task("drawer", robot=name, seed=0, render=False, evaluations=180_000))


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_door_task_succeeds_with_another_robot(name):
    # the iiwa's inline wrist passes the wall's end beside the doorway closely (its robot file's tool)
    _assert_verified(run_task("door", robot=name, seed=0, render=False, evaluations=180_000))


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_four_object_rearrangement_succeeds_with_another_robot(name):
    _assert_verified(run_task("rearrange", objects=4, robot=name, seed=0, render=False, evaluations=180_000))


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_conventional_two_object_rearrangement_succeeds_with_another_robot(name):
    # a phase budget far above what the IK restarts and RRT need: the attempt counts bound the work
    _assert_verified(run_task("rearrange", encoding="conventional", objects=2, robot=name, seed=0,
                              render=False, evaluations=720_000))


@pytest.mark.slow
def test_a_conventional_move_holding_an_object_passes_a_place_another_object_lies_at():
    """The plan may drive, holding one cube, through the base pose of a table another cube lies on:
    the base pose is sampled for holding the cube above the lying one, and the move gets there."""
    from vkc_up.motion.actions import ActionRunner, MotionOptions
    from vkc_up.pipeline.motion import world_options
    from vkc_up.pipeline.options import PipelineOptions
    from vkc_up.robots.layout import seed_radius

    task = with_robot(rearrange(2, seed=0), "panda")
    src, other = task.initial["ball_1"], task.initial["ball_2"]
    # the pipeline's world: a cube resting on its table after the pick touches it, not collides
    with MotionSession(task, world_options=world_options(PipelineOptions())) as s:
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=720_000)), seed=0)
        for action in (f"(move base_start base_{src})", f"(pick ball_1 {src} base_{src})",
                       f"(move base_{src} base_{other})"):
            assert runner.execute(action).success, action
        assert s.vkc.attached == ["ball_1"] and not s.world.in_collision()
        lying, _ = s.world.link_pose("ball_2", "ball_2_base_link")
        base = s.state().base
        assert np.hypot(base[0] - lying[0], base[1] - lying[1]) < seed_radius(s.robot)


def test_the_srdf_disabled_pairs_seed_the_session_collision_list(tmp_path, arm_urdf, srdf_text):
    from vkc_up.motion.acm import LinkRef

    extra = '<disable_collisions link1="base" link2="l2" reason="Never"/>'  # no kinematic reason of ours
    (tmp_path / "mini.srdf").write_text(srdf_text.replace("<passive_joint", extra + "\n  <passive_joint"))
    path = tmp_path / "mini.yaml"
    path.write_text(f"urdf: {arm_urdf.name}\nsrdf: mini.srdf\ngroup: arm\nee_link: flange\n")
    with MotionSession(with_robot(drawer(), path)) as s:
        a, b = LinkRef("robot", "base"), LinkRef("robot", "l2")
        assert s.world.acm.is_disabled(a, b)
        assert "srdf" in (s.world.acm.disabled.get((a, b)) or s.world.acm.disabled.get((b, a)))
