"""The ``hand`` of a robot file: gripper joints with open / closed values (given, from the joints'
limits, or from the SRDF end effector's group states), contact links, the opening width; the hand is
held open; mistakes are one line naming the key."""

from __future__ import annotations

import pytest
from robot_texts import MINI_SRDF

from vkc_up.errors import RobotError
from vkc_up.robots import load_robot

STATES = MINI_SRDF.replace("</robot>", '<group_state name="open" group="hand"><joint name="finger_joint" value="0.03"/>'
                           '</group_state>\n<group_state name="close" group="hand"><joint name="finger_joint" '
                           'value="0.005"/></group_state>\n</robot>')


def _robot(tmp_path, text, srdf=STATES):
    (tmp_path / "mini.srdf").write_text(srdf)
    (tmp_path / "r.yaml").write_text("urdf: mini.urdf\nsrdf: mini.srdf\ngroup: arm\nee_link: flange\n" + text)
    return load_robot(tmp_path / "r.yaml")


def test_the_srdf_end_effector_gives_joints_states_and_links(tmp_path, arm_urdf):
    robot = _robot(tmp_path, "hand: {end_effector: gripper}\n")
    h = robot.hand
    assert h.joints == ("finger_joint",) and h.open == {"finger_joint": 0.03} and h.closed == {"finger_joint": 0.005}
    assert h.contact_links == ("finger",)
    assert robot.held["finger_joint"] == 0.03  # held open unless start says otherwise


def test_joint_values_and_limits_stand_in_for_states(tmp_path, arm_urdf):
    h = _robot(tmp_path, "hand: {joints: [finger_joint], closed: {finger_joint: 0.01}, contact: [finger, l2]}\n").hand
    assert h.open == {"finger_joint": 0.04} and h.closed == {"finger_joint": 0.01}  # open: the upper limit
    assert h.contact_links == ("finger", "l2")
    assert _robot(tmp_path, "hand: {joints: [finger_joint]}\nstart: {finger_joint: 0.0}\n").held["finger_joint"] == 0


def test_the_width_of_two_fingers_is_estimated(tmp_path):
    # pybullet_data's Panda: finger 2 mimics finger 1, each opens 0.04 m
    (tmp_path / "p.yaml").write_text(
        "urdf: pybullet_data:franka_panda/panda.urdf\ngroup: [panda_joint1, panda_joint2, panda_joint3, panda_joint4,"
        " panda_joint5, panda_joint6, panda_joint7]\nee_link: panda_hand\ntool: {xyz: [0, 0, 0.105], approach: "
        "[0, 0, 1], closing: [0, 1, 0]}\nhand: {joints: [panda_finger_joint1]}\n")
    h = load_robot(tmp_path / "p.yaml").hand
    assert h.width == pytest.approx(0.08)
    assert set(h.contact_links) == {"panda_leftfinger", "panda_rightfinger", "panda_hand"}


@pytest.mark.parametrize("text, message", [
    ("hand: {joints: [j2]}\n", "hand.joints: joint 'j2' is in the planning group"),
    ("hand: {joints: [finger_joint], end_effector: gripper}\n", "hand: give one of end_effector"),
    ("hand: {end_effector: gripper, open: wide}\n", "hand.open: names group state 'wide', which is none of the "
                                                   "hand's (open, close)"),
    ("hand: {joints: [finger_joint], open: {j1: 0.1}}\n", "hand.open.j1: joint 'j1' is not a hand joint"),
    ("hand: {end_effector: fist}\n", "hand.end_effector: end effector 'fist' is none of the SRDF's (gripper)"),
    ("hand: {joints: [finger_joint], grip: 3}\n", "hand: unknown key 'grip'"),
])
def test_hand_mistakes_are_one_line(tmp_path, arm_urdf, text, message):
    with pytest.raises(RobotError, match="r.yaml: " + message.replace("(", r"\(").replace(")", r"\)")):
        _robot(tmp_path, text)
