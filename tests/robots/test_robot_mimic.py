"""A robot file's ``mimic`` section couples joints the URDF leaves independent, as the URDF's
``<mimic>`` would (example-robot-data's TIAGo has the Hey5's finger segments as free joints, where
the hand's motors drive them); every misuse is one line naming the key."""

from __future__ import annotations

import pytest
from robot_texts import ARM_URDF

from vkc_up.errors import RobotError
from vkc_up.robots import load_robot

GOOD = "urdf: m.urdf\ngroup: [j1, j2]\nee_link: flange\n"
#: a second finger, independent in the URDF
TWO_FINGERS = ARM_URDF.replace("</robot>", (
    '<link name="finger2"/><joint name="finger2_joint" type="prismatic"><parent link="flange"/>'
    '<child link="finger2"/><axis xyz="0 1 0"/><limit lower="-0.04" upper="0.04" velocity="0.1" effort="1"/>'
    '</joint>\n</robot>'))


@pytest.fixture
def robot_dir(tmp_path):
    (tmp_path / "m.urdf").write_text(TWO_FINGERS)
    return tmp_path


def _load(robot_dir, extra: str):
    (robot_dir / "robot.yaml").write_text(GOOD + extra)
    return load_robot(robot_dir / "robot.yaml")


def test_a_coupled_joint_follows_its_driver(robot_dir):
    free = _load(robot_dir, "")
    assert "finger2_joint" in free.tree.movable_joint_names
    robot = _load(robot_dir, "start: {finger_joint: 0.03}\n"
                             "mimic: {finger2_joint: {joint: finger_joint, multiplier: -1, offset: 0.001}}\n")
    assert "finger2_joint" in robot.tree.mimic_joint_names and "finger2_joint" not in robot.held
    fk = robot.planning_tree().fk(robot.home)
    assert fk["finger2"][:3, 3] - fk["flange"][:3, 3] == pytest.approx([0, -0.029, 0])


BAD = {
    "unknown joint": ("mimic: {ghost: {joint: finger_joint}}\n",
                      "mimic.ghost: the coupled joint 'ghost' is not a movable joint of the URDF"),
    "fixed driver": ("mimic: {finger2_joint: {joint: tool_joint}}\n",
                     "mimic.finger2_joint: the driver 'tool_joint' is not a movable joint of the URDF"),
    "no driver": ("mimic: {finger2_joint: {multiplier: 2}}\n", "mimic.finger2_joint: needs 'joint'"),
    "unknown key": ("mimic: {finger2_joint: {joint: finger_joint, gain: 2}}\n",
                    "mimic.finger2_joint: unknown key 'gain' (known: joint, multiplier, offset)"),
    "a chain of couplings": ("mimic: {finger2_joint: {joint: finger_joint}, finger_joint: {joint: j2}}\n",
                             "mimic.finger2_joint: the driver 'finger_joint' must be an independent joint"),
    "coupled to itself": ("mimic: {finger2_joint: {joint: finger2_joint}}\n",
                          "mimic.finger2_joint: the driver 'finger2_joint' must be an independent joint"),
    "not a number": ("mimic: {finger2_joint: {joint: finger_joint, multiplier: big}}\n",
                     "mimic.finger2_joint.multiplier: expected a finite number, got 'big'"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_a_bad_coupling_is_one_line(robot_dir, case):
    extra, message = BAD[case]
    with pytest.raises(RobotError) as err:
        _load(robot_dir, extra)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_joint_the_urdf_already_couples_is_refused(robot_dir):
    (robot_dir / "m.urdf").write_text(TWO_FINGERS.replace("</joint>\n</robot>",
                                                          '<mimic joint="finger_joint"/></joint>\n</robot>'))
    with pytest.raises(RobotError, match="the coupled joint 'finger2_joint' already mimics 'finger_joint' in the URDF"):
        _load(robot_dir, "mimic: {finger2_joint: {joint: finger_joint}}\n")
