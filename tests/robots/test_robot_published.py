"""The robots shipped from example-robot-data with their published files unmodified (TIAGo, PR2 with
one arm, a UR5 on a pedestal): their files are the installed distribution's, the drawer task runs
through ``vkc-up demo``; a robot whose group drives a mimic joint moves it in the trajectory files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from robot_texts import needs_erd

from vkc_up.cli import main
from vkc_up.kinematics.urdf_source import installed_share_dir
from vkc_up.robots import load_robot

PUBLISHED = ("erd_tiago", "erd_pr2", "erd_ur5")


@needs_erd
@pytest.mark.parametrize("name", PUBLISHED)
def test_the_urdf_and_srdf_are_the_installed_distributions(name):
    robot = load_robot(name)
    share = installed_share_dir("example-robot-data").resolve()
    assert share in robot.urdf.resolve().parents
    if name != "erd_tiago":  # example-robot-data ships no SRDF for TIAGo: vkc_up's sits beside the file
        assert share in __import__("pathlib").Path(robot.srdf.source).resolve().parents
    assert robot.warnings == () or all(":" in w for w in robot.warnings)


@needs_erd
def test_pr2_plans_one_arm_on_its_srdf_virtual_joint_and_holds_the_rest():
    robot = load_robot("erd_pr2")
    assert robot.base.link == "base_footprint" and [v.type for v in robot.srdf.virtual_joints] == ["planar"]
    assert robot.group == ("r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint",
                           "r_elbow_flex_joint", "r_forearm_roll_joint", "r_wrist_flex_joint", "r_wrist_roll_joint")
    assert robot.planning_tree().movable_joint_names == [*robot.group, *robot.hand.joints]  # the rest held
    # the SRDF's "base" group names the planar virtual joint; groups nobody uses are not refused
    assert robot.hand.joints == ("r_gripper_l_finger_joint",) and 0.05 < robot.hand.width < 0.2


@needs_erd
def test_the_ur5_world_link_gives_way_to_the_virtual_base():
    robot = load_robot("erd_ur5")
    assert robot.tree.root == "base_link" and "world" not in robot.tree.links


@needs_erd
@pytest.mark.slow
@pytest.mark.parametrize("name", PUBLISHED)
def test_the_drawer_task_runs_through_the_demo(name, tmp_path, capfd):
    assert main(["demo", "--task", "drawer", "--robot", name, "--out", str(tmp_path / "out"), "--no-render"]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["success"] is True and summary["n_succeeded"] == 2
    assert "b3Warning" not in capfd.readouterr().err


@pytest.mark.slow
def test_mimic_joints_move_with_their_drivers_in_the_trajectory_files(tmp_path):
    """A counterweight on the Panda's base turns against joint 1 (a mimic joint of a group joint)."""
    import pybullet_data

    from vkc_up.kinematics import load_urdf, write_urdf
    from vkc_up.kinematics.tree import Joint, KinematicTree, Mimic, frame_link
    from vkc_up.pipeline import run_task
    from vkc_up.robots.description import SHIPPED_DIR
    from vkc_up.timing import read_trajectory

    panda = load_urdf(pybullet_data.getDataPath() + "/franka_panda/panda.urdf")
    cw = Joint("counterweight_joint", "revolute", "panda_link0", "counterweight", axis=np.array([0, 0, 1.0]),
               lower=-3.0, upper=3.0, velocity=2.0, effort=1.0, mimic=Mimic("panda_joint1", -1.0, 0.1))
    tree = KinematicTree([*panda.links.values(), frame_link("counterweight")], [*panda.joints.values(), cw],
                         name="panda_cw")
    write_urdf(tree, tmp_path / "panda_cw.urdf")
    text = (SHIPPED_DIR / "panda.yaml").read_text()
    (tmp_path / "panda_cw.yaml").write_text(text.replace("pybullet_data:franka_panda/panda.urdf", "panda_cw.urdf")
                                            .replace("name: panda", "name: panda_cw"))
    run = run_task("drawer", robot=str(tmp_path / "panda_cw.yaml"), seed=0, render=False, out=tmp_path / "out",
                   evaluations=180_000)
    assert run.success, run.reason
    segs, doc = read_trajectory(tmp_path / "out" / "trajectory.json")
    assert "counterweight_joint" in doc["joint_names"]
    moved = 0.0
    for seg in segs:
        q = dict(zip(seg.joint_names, seg.q.T))
        qd = dict(zip(seg.joint_names, seg.qd.T))
        assert np.allclose(q["counterweight_joint"], -q["panda_joint1"] + 0.1)
        assert np.allclose(qd["counterweight_joint"], -qd["panda_joint1"])
        moved = max(moved, float(np.ptp(q["counterweight_joint"])))
    assert moved > 0.01
    header = (tmp_path / "out" / "trajectory.csv").read_text().splitlines()[0]
    assert "q:counterweight_joint" in header
