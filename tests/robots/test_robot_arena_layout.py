"""The arena lays itself out from the task's robot (``vkc_up.robots.layout.arena_layout``,
``vkc_up.scene.generators.arena``), or is refused with the reason."""

import math

import numpy as np
import pytest
from robot_texts import needs_erd

from vkc_up.errors import TaskSpecError
from vkc_up.kinematics import se3
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.robots import task_robot
from vkc_up.robots.layout import (HAND_SPARE, REACH_MARGIN, TOOL_GAP, ArenaLayout, arena_layout,
                                  lowest_hand_tcp, lowest_top_grasp)
from vkc_up.scene.generators import TABLE0_EDGE, arena, get_task


def _objects(task):
    return {o.name: o for o in task.objects}


def _place(task, name):
    return next(p for p in task.places if p.name == name)


def _tcp_in_world(task, robot, obj, place, link_z=0.0):
    """The TCP of ``robot`` holding ``obj`` (its task grasp) with ``obj`` at ``place``'s pose (its
    grasp link ``link_z`` above its root)."""
    g = obj.grasp.pose
    world_T_link = se3.pose_to_matrix(place.pose.xyz, place.pose.quat) @ se3.translation((0, 0, link_z))
    return world_T_link @ se3.pose_to_matrix(g.xyz, g.quat) @ robot.tool.tcp


def test_the_husky_keeps_the_authors_arena():
    assert get_task("arena", robot="husky_ur5e") == arena() == get_task("arena")
    assert _objects(arena())["marker0"].params == {"size": 0.2}


def test_a_hand_gets_a_cube_and_stick_it_holds_with_room_to_spare():
    robot = task_robot("erd_tiago")
    layout = arena_layout(robot)
    assert layout.cube_size == layout.stick_thickness
    assert 0.04 <= layout.cube_size <= robot.hand.width - 2 * HAND_SPARE + 1e-9
    task = with_robot(get_task("arena", robot="erd_tiago"), "erd_tiago")  # not refused: it fits
    objs = _objects(task)
    assert objs["marker0"].params["size"] == layout.cube_size
    assert objs["stick0"].params == {"length": 0.5, "thickness": layout.stick_thickness}
    # the stick's grasp on its table is from above, closing across the stick
    T = _tcp_in_world(task, robot, objs["stick0"], _place(task, "loc_on_table1"), layout.stick_thickness / 2)
    approach = T[:3, :3] @ np.asarray(robot.tool.approach)
    assert approach[2] < -0.99
    # the open hand's fingertips stay above the table the stick lies on
    from vkc_up.robots.hand_geometry import hand_extent

    assert T[2, 3] - hand_extent(robot).forward >= 0.72


def test_a_robot_without_a_hand_gets_a_cube_whose_top_it_reaches():
    robot = task_robot("kuka_iiwa")
    layout = arena_layout(robot)
    lowest = lowest_top_grasp(robot)
    assert layout.cube_size >= 0.2 and layout.cube_size >= lowest + REACH_MARGIN - 1e-9
    task = with_robot(get_task("arena", robot="kuka_iiwa"), "kuka_iiwa")
    objs = _objects(task)
    ground = _place(task, "loc_on_ground")
    T = _tcp_in_world(task, robot, objs["marker0"], ground)
    # the point TCP on the cube's top face, from above
    assert T[2, 3] == pytest.approx(ground.pose.xyz[2] + layout.cube_size / 2, abs=0.01)
    assert (T[:3, :3] @ np.asarray(robot.tool.approach))[2] < -0.99
    # the same grasp puts the stick over the cube, its bottom at least TOOL_GAP above the cube's top
    stick_z = ground.pose.xyz[2] + objs["marker0"].grasp.pose.xyz[2]
    assert stick_z - layout.stick_thickness / 2 >= ground.pose.xyz[2] + layout.cube_size / 2 + TOOL_GAP - 1e-9
    assert stick_z + layout.stick_thickness / 2 < 0.76  # under the table top


def test_only_the_stick_goes_under_the_table():
    for name in ("kuka_iiwa", "erd_tiago"):
        layout = arena_layout(task_robot(name))
        task = get_task("arena", robot=name)
        under = _place(task, "loc_under_table0")
        assert under.pose.xyz[1] - layout.cube_size / 2 > TABLE0_EDGE  # the cube is under the table
        # the stick's grasp, 0.1 m from its far end, is in front of the edge when its tip is over the cube
        robot = task_robot(name)
        swapped = with_robot(task, name)
        stick_T_tcp = se3.pose_to_matrix(*_pose_of(_objects(swapped)["stick0"].grasp)) @ robot.tool.tcp
        world_T_stick = (se3.pose_to_matrix(under.pose.xyz, under.pose.quat)
                         @ se3.pose_to_matrix(*_pose_of(_objects(task)["marker0"].grasp)))
        tcp = (world_T_stick @ stick_T_tcp)[:3, 3]
        assert tcp[1] < TABLE0_EDGE - 0.1 and abs(tcp[0] - under.pose.xyz[0]) < 1e-6
        assert tcp[2] > 0.1  # above the floor, below the table: the hand holds it from above


def _pose_of(grasp):
    return grasp.pose.xyz, grasp.pose.quat


def _narrow_hand(tmp_path, width):
    """The shipped panda's file with its hand said to open ``width`` m."""
    from vkc_up.robots.description import robot_file

    import yaml

    data = yaml.safe_load(robot_file("panda").read_text())
    data["hand"]["width"], data["name"] = width, "narrow_panda"
    path = tmp_path / "narrow_panda.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_hand_too_narrow_for_the_smallest_cube_is_refused_with_the_reason(tmp_path):
    path = _narrow_hand(tmp_path, 0.04)
    with pytest.raises(TaskSpecError, match=r"task 'arena' with robot 'narrow_panda': its hand opens 0\.040 m, so "
                                            r"the cube and the stick it holds with 1 cm spare each side would be "
                                            r"0\.020 m, less than the 0\.03 m the arena takes"):
        get_task("arena", robot=str(path))


def test_a_hand_that_does_not_reach_the_floor_cube_is_refused_with_the_heights():
    # erd_panda's published joint limits (elbow and shoulder short of the pybullet_data panda's):
    # tried, its run fails at the pick off the floor, with no IK for the pre-grasp
    with pytest.raises(TaskSpecError, match=r"task 'arena' with robot 'erd_panda': a top grasp of the cube on the floor "
                                            r"is out of its reach: pointing straight down at 0\.33 m or more from its base "
                                            r"axis its TCP gets no lower than 0\.03\d m .* needs it at 0\.030 m"):
        get_task("arena", robot="erd_panda")
    assert lowest_hand_tcp(task_robot("panda"), 0.33) < 0.03  # the panda's looser limits reach it


@needs_erd
def test_the_pr2_is_refused_for_the_floor_grasp_its_run_fails_at_first():
    # its pads 5.2 cm apart hold a 3 cm cube and stick; tried with the check bypassed, the run gets
    # through the pick through the stick and the cabinet's opening and fails at the pick off the
    # floor (no IK for any of the cube's four top grasps' pre-grasps)
    with pytest.raises(TaskSpecError, match=r"task 'arena' with robot 'erd_pr2': a top grasp of the cube on the floor "
                                            r"is out of its reach: .* no lower than 0\.04\d m .* the 0\.03 m cube \(as "
                                            r"wide as its 0\.052 m hand holds\) needs it at 0\.024 m"):
        get_task("arena", robot="erd_pr2")


def test_a_robot_needing_a_cube_taller_than_the_cabinet_takes_is_refused(monkeypatch):
    import vkc_up.robots.layout as layout

    monkeypatch.setattr(layout, "lowest_top_grasp", lambda robot: 0.6)
    with pytest.raises(TaskSpecError, match=r"its TCP reaches no lower than 0\.60 m pointing down, so the "
                                            r"cube would have to be 1\.00 m, more than the 0\.40 m"):
        layout.arena_layout(task_robot("kuka_iiwa"))


def test_the_layout_follows_the_hand_opening(monkeypatch):
    from dataclasses import replace

    robot = task_robot("erd_tiago")
    wide = replace(robot, hand=replace(robot.hand, width=0.15))
    assert arena_layout(wide).cube_size == pytest.approx(0.13)
    assert ArenaLayout().cube_size == 0.2 and not ArenaLayout().top_grasps
    assert math.isinf(lowest_top_grasp(robot, distance=5.0))


@pytest.mark.slow  # a child process loading the robot
def test_the_demo_refuses_an_arena_too_small_for_the_hand_before_any_motion_with_one_line(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "vkc_up.cli", "demo", "--task", "arena", "--robot",
                           str(_narrow_hand(tmp_path, 0.04)), "--no-render", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and not ln.startswith("pybullet build")]
    assert len(lines) == 1 and "task 'arena' with robot 'narrow_panda': its hand opens 0.040 m" in lines[0]
    assert "planning motions" not in proc.stdout + proc.stderr
    assert not out.exists()


@pytest.mark.slow  # the whole arena, ten actions
def test_the_pandas_arena_runs_with_a_cube_and_stick_its_hand_holds():
    import vkc_up

    assert _objects(get_task("arena", robot="panda"))["marker0"].params == {"size": 0.06}
    run = vkc_up.run_task("arena", robot="panda", seed=0, render=False)
    assert run.success, run.reason
    assert len(run.actions) == 10
    assert all(a.verified and a.replay_collisions == 0 for a in run.actions)
