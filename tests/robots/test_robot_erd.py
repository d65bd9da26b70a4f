"""The Panda of ``example-robot-data`` with its MoveIt SRDF (shipped robot ``erd_panda``): the files are
found through the installed distribution, the SRDF's groups, disabled pairs and group states are read
and used; without the package the robot fails with one line saying how to install it. (FK against
PyBullet and ``vkc-up robot check``: the shipped-robot tests, test_robot_fk_pybullet.py and
test_robot_check_cli.py.)"""

from __future__ import annotations

import pytest
from robot_texts import needs_erd

from vkc_up.errors import RobotError
from vkc_up.robots import load_robot
from vkc_up.robots.pairs import disabled_pairs

ARM = tuple(f"panda_joint{i}" for i in range(1, 8))


@needs_erd
def test_the_files_come_from_the_installed_distribution():
    from importlib import metadata

    robot = load_robot("erd_panda")
    dist = metadata.distribution("example-robot-data")
    root = str(dist.locate_file(""))
    assert str(robot.urdf).startswith(root) and robot.srdf.source.startswith(root)
    assert robot.urdf.name == "panda.urdf" and robot.srdf.source.endswith("panda.srdf")


@needs_erd
def test_the_srdf_groups_disabled_pairs_and_states_are_read_and_used():
    robot = load_robot("erd_panda")
    s = robot.srdf
    assert set(s.groups) == {"arm", "hand", "arm_and_hand"}
    assert robot.group == ARM  # the robot file's group: the SRDF's "arm"
    assert set(robot.held) == {"panda_finger_joint1"}  # finger 2 mimics finger 1
    default = {g.name: g for g in s.group_states}["default"]
    assert default.group == "arm_and_hand" and default.as_dict()["panda_joint4"] == pytest.approx(-2.35619)
    assert all(robot.home[n] == pytest.approx(default.as_dict()[n]) for n in ARM)  # home = the SRDF default
    assert [e.parent_link for e in s.end_effectors] == ["panda_hand_tcp"]
    assert len(s.disabled_collisions) == 35
    pairs = {frozenset((p.link1, p.link2)): p.reason for p in disabled_pairs(robot)}
    assert pairs[frozenset(("panda_link0", "panda_link2"))] == "srdf: Never"
    assert pairs[frozenset(("panda_hand", "panda_link5"))] == "srdf: Default"
    tcp = robot.tree.fk()["panda_hand_tcp"]
    hand = robot.tree.fk()["panda_hand"]
    assert (hand @ robot.tool.tcp) == pytest.approx(tcp)  # the tool frame is the SRDF's end effector


def test_a_package_that_is_not_installed_is_one_line_saying_how_to_get_it(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text("urdf: package://vkc-up-no-such-package/robots/arm.urdf\ngroup: [j1]\nee_link: tip\n")
    with pytest.raises(RobotError) as err:
        load_robot(f)
    msg = str(err.value)
    assert "\n" not in msg and "package 'vkc-up-no-such-package' is not installed" in msg
    assert "pip install vkc-up-no-such-package" in msg and "ROS_PACKAGE_PATH" in msg
