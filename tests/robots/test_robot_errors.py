"""Bad robot files: each problem is one RobotError line naming the file and key (user values cut to
~80 characters), and ``vkc-up robot check`` exits 2 with that line and writes nothing."""

from __future__ import annotations

import pytest
from robot_texts import ARM_URDF

from vkc_up.cli import main
from vkc_up.errors import RobotError
from vkc_up.robots import load_robot

GOOD = "urdf: mini.urdf\ngroup: [j1, j2]\nee_link: flange\n"

LOOP_URDF = ARM_URDF.replace("</robot>", '<joint name="loop" type="fixed"><parent link="l2"/><child link="l1"/>'
                             "</joint>\n</robot>")
MESH_URDF = ARM_URDF.replace('<box size="0.4 0.3 0.2"/>', '<mesh filename="meshes/base.stl"/>')
WORLD_URDF = ARM_URDF.replace('<link name="base">', '<link name="world"/><joint name="world_joint" type="fixed">'
                              '<parent link="world"/><child link="base"/></joint><link name="base">')
BAD_SRDF = ('<?xml version="1.0"?>\n<robot name="mini">\n<group name="arm">\n'
            '  <chain base_link="base" tip_link="gripper_tip"/>\n</group>\n</robot>\n')
VJ_SRDF = ('<?xml version="1.0"?>\n<robot name="mini">\n<virtual_joint name="v" type="fixed" parent_frame="world" '
           'child_link="l1"/>\n</robot>\n')

CASES = {
    "unknown key": (GOOD + "gripper: parallel\n", "unknown key 'gripper' (known: name, urdf, srdf, group"),
    "unknown nested key": (GOOD + "tool: {offset: [0, 0, 1]}\n", "tool: unknown key 'offset' (known: xyz, rpy,"),
    "kinematic loop": (GOOD.replace("mini.urdf", "loop.urdf"), "link 'l1' has two parent joints"),
    "missing mesh": (GOOD.replace("mini.urdf", "mesh.urdf"), "mesh file 'meshes/base.stl' does not exist (looked at "),
    "ee outside the chain": (GOOD.replace("flange", "l1"),
                             "ee_link: end-effector 'l1' is outside the group's chain: group joint 'j2' does not"),
    "srdf names a missing link": (GOOD.replace("group: [j1, j2]", "srdf: bad.srdf\ngroup: arm"),
                                  ':4: <group name="arm">: chain tip \'gripper_tip\' is not a link of the URDF'),
    "group with no joint": (GOOD.replace("[j1, j2]", "[]"), "group: the group has no movable joint"),
    "group of a fixed joint": (GOOD.replace("[j1, j2]", "[tool_joint]"), "joint 'tool_joint' is a fixed joint"),
    "virtual joint off the root": (GOOD.replace("group: [j1, j2]", "srdf: vj.srdf\ngroup: [j1, j2]"),
                                   "base.link: the SRDF's virtual_joint 'v' (line 3) holds link 'l1', but the "
                                   "virtual base moves the URDF's root 'base'"),
    "home outside limits": (GOOD + "home: {j2: 2.0}\n", "home.j2: value 2 is outside the joint limits [-1.5, 1.5]"),
    "configuration outside limits": (GOOD + "configurations: {up: {j1: -3}}\n",
                                     "configurations.up.j1: value -3 is outside the joint limits [-2, 2]"),
    "home of a joint outside the group": (GOOD + "home: {finger_joint: 0.01}\n",
                                          "home.finger_joint: joint 'finger_joint' is not in the planning group"),
    "urdf not found": (GOOD.replace("mini.urdf", "nope.urdf"), "urdf: URDF 'nope.urdf' not found (tried "),
    "tool axes not perpendicular": (GOOD + "tool: {approach: [1, 0, 0], closing: [1, 1, 0]}\n",
                                    "tool: approach and closing axes must be perpendicular"),
    "missing key": ("urdf: mini.urdf\ngroup: [j1]\n", "missing key 'ee_link'"),
    "not a number": (GOOD + "base: {z: high}\n", "base.z: expected a finite number, got 'high'"),
}


@pytest.fixture
def robot_dir(tmp_path):
    for name, text in (("mini.urdf", ARM_URDF), ("loop.urdf", LOOP_URDF), ("mesh.urdf", MESH_URDF),
                       ("world.urdf", WORLD_URDF), ("bad.srdf", BAD_SRDF),
                       ("vj.srdf", VJ_SRDF)):
        (tmp_path / name).write_text(text)
    return tmp_path


def test_the_good_file_loads(robot_dir):
    (robot_dir / "robot.yaml").write_text(GOOD)
    assert load_robot(robot_dir / "robot.yaml").group == ("j1", "j2")


@pytest.mark.parametrize("case", list(CASES))
def test_bad_robot_file_is_one_line(robot_dir, case):
    text, message = CASES[case]
    path = robot_dir / "robot.yaml"
    path.write_text(text)
    with pytest.raises(RobotError) as err:
        load_robot(path)
    assert message in str(err.value)
    assert "\n" not in str(err.value) and str(err.value).startswith(str(robot_dir))


def test_the_mesh_error_names_the_path_it_tried(robot_dir):
    path = robot_dir / "robot.yaml"
    path.write_text(CASES["missing mesh"][0])
    with pytest.raises(RobotError, match="looked at " + str(robot_dir / "meshes" / "base.stl")):
        load_robot(path)


def test_a_fixed_world_root_from_pybullet_data_is_dropped(tmp_path):
    """xArm6 in pybullet_data is bolted to a ``world`` link: the virtual base takes the world joint's place."""
    path = tmp_path / "xarm.yaml"
    path.write_text("urdf: pybullet_data:xarm/xarm6_robot.urdf\ngroup: [joint1, joint2, joint3, joint4, joint5, "
                    "joint6]\nee_link: link6\n")
    robot = load_robot(path)
    assert robot.tree.root == robot.base.link == "link_base" and "world" not in robot.tree.links
    assert "world_joint" not in robot.tree.joints


def test_a_root_fixed_to_a_world_link_is_accepted(robot_dir):
    (robot_dir / "robot.yaml").write_text(GOOD.replace("mini.urdf", "world.urdf"))
    robot = load_robot(robot_dir / "robot.yaml")
    assert robot.tree.root == robot.base.link == "base"
    assert robot.vkc().tree.parent_joint["base"].name == "virtual_base_yaw"


def test_a_world_root_with_a_movable_joint_is_refused(robot_dir):
    (robot_dir / "slide.urdf").write_text(ARM_URDF.replace('<link name="base">', (
        '<link name="world"/><joint name="rail" type="prismatic"><parent link="world"/><child link="base"/>'
        '<limit lower="0" upper="1" velocity="1" effort="1"/></joint><link name="base">')))
    (robot_dir / "robot.yaml").write_text(GOOD.replace("mini.urdf", "slide.urdf"))
    with pytest.raises(RobotError, match="root 'world' holds the robot by prismatic joint 'rail'"):
        load_robot(robot_dir / "robot.yaml")


def test_long_user_values_are_cut(robot_dir):
    path = robot_dir / "robot.yaml"
    path.write_text(GOOD + f"{'x' * 500}: 1\n")
    with pytest.raises(RobotError) as err:
        load_robot(path)
    from vkc_up.robots.schema import TOP_KEYS

    known = len(", ".join(TOP_KEYS))  # the message lists the known keys after the cut value
    assert "x" * 90 not in str(err.value) and len(str(err.value)) < 120 + known + len(str(path))


def test_unknown_robot_name():
    with pytest.raises(RobotError, match=r"robot 'fetch' is neither a robot file nor a shipped robot \(shipped: "):
        load_robot("fetch")


@pytest.mark.parametrize("case", ["unknown key", "kinematic loop", "missing mesh", "ee outside the chain",
                                  "srdf names a missing link", "group with no joint", "virtual joint off the root",
                                  "home outside limits"])
def test_robot_check_exits_2_with_one_line_and_writes_nothing(robot_dir, case, capsys):
    text, message = CASES[case]
    path = robot_dir / "robot.yaml"
    path.write_text(text)
    out = robot_dir / "out"
    assert main(["robot", "check", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("vkc-up robot: error: ") and message in err
    assert not out.exists()


def test_a_base_link_other_than_the_root(robot_dir):
    path = robot_dir / "robot.yaml"
    path.write_text(GOOD + "base: {link: l1}\n")
    with pytest.raises(RobotError, match="base.link: link 'l1' is not the URDF's root 'base'; the virtual base"):
        load_robot(path)


@pytest.mark.parametrize("kind", ["fixed", "floating", "planar"])
def test_every_virtual_joint_type_on_the_root_maps_onto_the_virtual_base(robot_dir, kind):
    (robot_dir / "v.srdf").write_text(f'<?xml version="1.0"?>\n<robot name="mini">\n<virtual_joint name="v" '
                                      f'type="{kind}" parent_frame="world" child_link="base"/>\n</robot>\n')
    (robot_dir / "robot.yaml").write_text(GOOD.replace("group: [j1, j2]", "srdf: v.srdf\ngroup: [j1, j2]"))
    robot = load_robot(robot_dir / "robot.yaml")
    assert robot.base.link == "base" and robot.dof == 5


def test_robot_check_prints_the_srdf_warnings(robot_dir, capsys):
    (robot_dir / "w.srdf").write_text('<?xml version="1.0"?>\n<robot name="mini">\n<gripper name="g"/>\n'
                                      '<group name="other"><link name="ghost"/></group>\n</robot>\n')
    (robot_dir / "robot.yaml").write_text(GOOD.replace("group: [j1, j2]", "srdf: w.srdf\ngroup: [j1, j2]"))
    assert main(["robot", "check", str(robot_dir / "robot.yaml"), "--samples", "200"]) == 0
    out = capsys.readouterr().out
    assert f"warning: {robot_dir / 'w.srdf'}:3: <gripper>: unknown element inside <robot>, skipped" in out
    assert f"warning: {robot_dir / 'w.srdf'}:4: <group name=\"other\">: link 'ghost' is not a link" in out


def test_a_mimic_joint_is_held_with_its_driver_outside_its_own_limits(robot_dir):
    """PR2's gripper: a -1 mimic given the driver's range [0, 0.04] is not 'outside its limits'."""
    (robot_dir / "m.urdf").write_text(ARM_URDF.replace("</robot>", (
        '<link name="finger2"/><joint name="finger2_joint" type="prismatic"><parent link="flange"/>'
        '<child link="finger2"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/>'
        '<mimic joint="finger_joint" multiplier="-1"/></joint>\n</robot>')))
    (robot_dir / "robot.yaml").write_text(GOOD.replace("mini.urdf", "m.urdf") + "start: {finger_joint: 0.03}\n")
    robot = load_robot(robot_dir / "robot.yaml")
    assert "finger2_joint" not in robot.held and robot.held["finger_joint"] == 0.03
    fk = robot.planning_tree().fk(robot.home)
    assert fk["finger2"][:3, 3] - fk["flange"][:3, 3] == pytest.approx([0, -0.03, 0])
    (robot_dir / "robot.yaml").write_text(GOOD.replace("mini.urdf", "m.urdf")
                                          + "start: {finger_joint: 0.03, finger2_joint: 0.03}\n")
    with pytest.raises(RobotError, match="start.finger2_joint: joint 'finger2_joint' mimics 'finger_joint' and "
                                         "follows it: its value there is -0.03, not 0.03"):
        load_robot(robot_dir / "robot.yaml")
