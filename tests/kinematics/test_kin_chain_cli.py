"""``vkc-up chain`` and its Python equivalent :func:`vkc_up.kinematics.export.export_chain`."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vkc_up.cli import main
from vkc_up.errors import KinematicsError
from vkc_up.kinematics import JointMap, load_urdf
from vkc_up.kinematics.export import export_chain
from vkc_up.kinematics.models import model_path

CABINET_ARGS = [
    "--object", str(model_path("cabinet")), "--attach", "cabinet_handle_link",
    "--grasp", "-0.2", "0", "0", "0", "0", "0", "1",
    "--object-pose", "0", "-2.3", "0", "0", "0", "-0.7071068", "0.7071068",
    "--object-q", "cabinet_cabinet_door_joint=-0.3", "--base", "0.1", "-1.0", "-1.5",
]


@pytest.mark.parametrize("robot", ["husky_ur5e", str(model_path("husky_ur5e"))])
def test_the_default_robot_is_husky_ur5e_s_description_and_equals_its_urdf(robot, tmp_path):
    """The default comes from the shipped robot file; its chain is the URDF's with the file's EE link."""
    assert main(["chain", "--out", str(tmp_path / "default.urdf")]) == 0
    assert main(["chain", "--robot", robot, "--ee", "ur_arm_ee_link", "--out", str(tmp_path / "r.urdf")]) == 0
    assert (tmp_path / "default.json").read_text() == (tmp_path / "r.json").read_text()
    a, b = load_urdf(tmp_path / "default.urdf"), load_urdf(tmp_path / "r.urdf")
    q = dict(zip(a.movable_joint_names, np.random.default_rng(2).uniform(-1, 1, len(a.movable_joint_names))))
    pa, pb = a.fk(q), b.fk(q)
    assert pa.keys() == pb.keys() and all(np.abs(pa[n] - pb[n]).max() < 1e-12 for n in pa)


def test_a_robot_file_gives_its_ee_link_base_height_and_group(tmp_path, capsys):
    assert main(["chain", "--robot", "panda", "--out", str(tmp_path / "p.urdf"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    # 3 + 7 arm joints + the finger joint, which closes and opens in the chain (finger 2 mimics it)
    assert summary["ee_link"] == "panda_hand" and summary["dof"] == 11
    tree = load_urdf(tmp_path / "p.urdf")
    assert "panda_finger_joint1" in tree.movable_joint_names
    assert tree.link_pose("panda_link0")[2, 3] == pytest.approx(0.45)  # the file's base height
    assert main(["chain", "--robot", "panda", "--ee", "panda_link7", "--out", str(tmp_path / "q.urdf"),
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["ee_link"] == "panda_link7"


def test_a_bare_urdf_without_ee_fails_with_one_line_listing_leaf_links(tmp_path, capsys):
    assert main(["chain", "--robot", str(model_path("husky_ur5e")), "--out", str(tmp_path / "x.urdf")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--ee" in err
    assert "leaf links: " in err and "gripper_tcp_link" in err and "ur_arm_base_link," not in err
    assert not (tmp_path / "x.urdf").exists()
    with pytest.raises(KinematicsError, match="leaf links"):
        export_chain(model_path("husky_ur5e"), tmp_path / "x.urdf")


def test_robot_alone_on_the_virtual_base(tmp_path, capsys):
    out = tmp_path / "robot.urdf"
    assert main(["chain", "--robot", "husky_ur5e", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["dof"] == 9 and summary["tip_link"] == "ur_arm_ee_link"
    tree = load_urdf(out)
    assert tree.root == "world" and len(tree.movable_joint_names) == 9
    assert JointMap.load(tmp_path / "robot.json").joint_names == summary["joint_names"]


def test_robot_with_cabinet(tmp_path, capsys):
    out = tmp_path / "cab.urdf"
    assert main(["chain", *CABINET_ARGS, "--out", str(out), "--map", str(tmp_path / "m.json")]) == 0
    text = capsys.readouterr().out
    assert "10 DoF" in text and "cabinet_cabinet_door_joint: cabinet cabinet_cabinet_door_joint sign -1" in text
    jm = JointMap.load(tmp_path / "m.json")
    assert jm.joints["cabinet_cabinet_door_joint"].sign == -1
    assert jm.tip_link == "cabinet_base_link"
    import pybullet as p

    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(out), useFixedBase=True, physicsClientId=cid)
        n = p.getNumJoints(body, physicsClientId=cid)
        movable = [i for i in range(n) if p.getJointInfo(body, i, physicsClientId=cid)[2] != p.JOINT_FIXED]
        assert len(movable) == 10
    finally:
        p.disconnect(cid)


def test_python_api_writes_the_same_files(tmp_path):
    urdf = ["--robot", str(model_path("husky_ur5e")), "--ee", "ur_arm_ee_link"]
    assert main(["chain", *urdf, *CABINET_ARGS, "--out", str(tmp_path / "cli.urdf")]) == 0
    vkc, jm = export_chain(
        model_path("husky_ur5e"), tmp_path / "api.urdf", ee_link="ur_arm_ee_link", object=model_path("cabinet"),
        attach="cabinet_handle_link", grasp=((-0.2, 0, 0), (0, 0, 0, 1)),
        object_pose=((0, -2.3, 0), (0, 0, -0.7071068, 0.7071068)), object_q={"cabinet_cabinet_door_joint": -0.3},
        base_pose=(0.1, -1.0, -1.5),
    )
    assert (tmp_path / "cli.urdf").read_text() == (tmp_path / "api.urdf").read_text()
    assert (tmp_path / "cli.json").read_text() == (tmp_path / "api.json").read_text()
    # the exported state: the door's VKC value is +0.3 and the gripper holds the handle
    assert vkc.q["cabinet_cabinet_door_joint"] == pytest.approx(0.3)
    P = vkc.fk()
    assert np.linalg.norm(P["gripper_tcp_link"][:3, 3] - P["cabinet_handle_link"][:3, 3]) < 1e-9


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--object", str(model_path("cabinet"))], "give both an object URDF and its attach link"),
        (["--object", str(model_path("cabinet")), "--attach", "nope"], "attach link 'nope' is not in the tree"),
        (["--object", "missing.urdf", "--attach", "x"], "missing.urdf: no such URDF file (it does not exist)"),
        (["--grasp", "0", "0", "0", "0", "0", "0", "1"], "--grasp needs --object"),
        (["--robot-q", "elbow"], "--robot-q expects JOINT=VALUE"),
        (["--robot-q", "elbow=1"], "'elbow' is not a joint of the VKC"),
        (["--ee", "hand"], "end-effector link 'hand'"),
    ],
)
def test_bad_arguments_exit_2_and_write_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "x.urdf"
    assert main(["chain", *argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() and not (tmp_path / "x.json").exists()


def test_api_needs_object_and_attach_together(tmp_path):
    with pytest.raises(KinematicsError):
        export_chain(model_path("husky_ur5e"), tmp_path / "x.urdf", attach="cabinet_handle_link")
