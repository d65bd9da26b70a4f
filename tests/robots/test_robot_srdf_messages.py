"""SRDF refusals, each with its exact one-line message (file, line, element), and the values the
parser fills in: empty reasons, source lines, the group states a robot may use."""

from __future__ import annotations

import pytest

from robot_texts import ARM_URDF
from vkc_up.errors import RobotError
from vkc_up.robots.srdf import group_joints, parse_srdf, usable_states, validate_srdf


def _srdf(tmp_path, body: str):
    """An SRDF file whose third line is the first of ``body``; returns (path, parsed)."""
    path = tmp_path / "mini.srdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="mini">\n{body}\n</robot>\n')
    return path, parse_srdf(path)


def _refused(tmp_path, arm_tree, body: str, **kw) -> str:
    path, srdf = _srdf(tmp_path, body)
    with pytest.raises(RobotError) as info:
        validate_srdf(srdf, arm_tree, **kw)
    return str(info.value).replace(str(path), "F")


@pytest.mark.parametrize("body, message", [
    ('<virtual_joint name="v" type="planar" parent_frame="w" child_link="ghost"/>',
     "F:3: <virtual_joint name=\"v\">: child_link 'ghost' is not a link of the URDF"),
    ('<disable_collisions link1="base" link2="ghost"/>',
     "F:3: <disable_collisions>: link 'ghost' is not a link of the URDF"),
    ('<group name="g"><joint name="j1"/></group>\n<enable_collisions link1="ghost" link2="base"/>',
     "F:4: <enable_collisions>: link 'ghost' is not a link of the URDF"),
    ('<group name="g">\n  <link name="ghost"/>\n</group>', "F:4: <group name=\"g\">: link 'ghost' is not a link of the URDF"),
    ('<group name="g"><chain base_link="ghost" tip_link="flange"/></group>',
     "F:3: <group name=\"g\">: chain base 'ghost' is not a link of the URDF"),
    ('<group name="a"><group name="b"/></group><group name="b"><group name="a"/></group>',
     "F:3: <group name=\"b\">: subgroups form a cycle: a -> b -> a"),  # b's member closes it
    ('<group name="a"><group name="nope"/></group><group name="b"><joint name="j1"/></group>',
     "F:3: <group name=\"a\">: no group 'nope' in the SRDF (groups: a, b)"),
    ('<end_effector name="e" parent_link="ghost" group="g"/>',
     "F:3: <end_effector name=\"e\">: parent_link 'ghost' is not a link of the URDF"),
    ('<group name="g"><joint name="j1"/></group><end_effector name="e" parent_link="l1" group="g" '
     'parent_group="arm"/>', "F:3: <end_effector name=\"e\">: parent_group 'arm' is not a group of the SRDF"),
    ('<group_state name="s" group="arm"><joint name="j1" value="1"/></group_state>',
     "F:3: <group_state name=\"s\">: group 'arm' is not a group of the SRDF"),
])
def test_each_name_the_urdf_or_srdf_lacks_is_one_exact_line(tmp_path, arm_tree, body, message):
    assert _refused(tmp_path, arm_tree, body) == message


def test_a_used_groups_end_effector_is_strict_an_unused_ones_a_warning(tmp_path, arm_tree):
    body = ('<group name="arm"><chain base_link="base" tip_link="flange"/></group>\n'
            '<end_effector name="e" parent_link="ghost" group="arm"/>')
    assert _refused(tmp_path, arm_tree, body, used=("arm",)) == \
        "F:4: <end_effector name=\"e\">: parent_link 'ghost' is not a link of the URDF"
    path, srdf = _srdf(tmp_path, body)
    assert validate_srdf(srdf, arm_tree, used=("hand",)) == [
        f"{path}:4: <end_effector name=\"e\">: parent_link 'ghost' is not a link of the URDF (skipped)"]


def test_group_joints_of_a_missing_group_names_the_groups(tmp_path, arm_tree):
    path, srdf = _srdf(tmp_path, '<group name="arm"><chain base_link="base" tip_link="flange"/></group>')
    with pytest.raises(RobotError) as info:
        group_joints(srdf, "legs", arm_tree)
    assert str(info.value) == f"{path}: group 'legs': no group 'legs' in the SRDF (groups: arm)"
    _, empty = _srdf(tmp_path, "")
    with pytest.raises(RobotError, match=r"no group 'legs' in the SRDF \(groups: none\)$"):
        group_joints(empty, "legs", arm_tree)


@pytest.mark.parametrize("body, message", [
    ('<group name="g"><joint name="j1" valu="1"/></group>',
     "F:3: <joint name=\"j1\">: unknown attribute 'valu' (known: name)"),
    ('<group_state name="s" group="g"><joint name="j1" valeu="1"/></group_state>',
     "F:3: <joint name=\"j1\">: unknown attribute 'valeu' (known: name, value)"),
    ('<end_effector name="e" parent_link="l1" group="g" parent="x"/>',
     "F:3: <end_effector name=\"e\">: unknown attribute 'parent' (known: name, parent_link, group, parent_group)"),
    ('<virtual_joint name="v" type="prismatic" parent_frame="w" child_link="base"/>',
     "F:3: <virtual_joint name=\"v\">: type 'prismatic' is not one of fixed, planar, floating"),
])
def test_malformed_elements_are_one_exact_line(tmp_path, body, message):
    path = tmp_path / "mini.srdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="mini">\n{body}\n</robot>\n')
    with pytest.raises(RobotError) as info:
        parse_srdf(path)
    assert str(info.value).replace(str(path), "F") == message


def test_a_missing_file_names_the_srdf(tmp_path):
    with pytest.raises(RobotError) as info:
        parse_srdf(tmp_path / "none.srdf")
    assert str(info.value).startswith(f"{tmp_path / 'none.srdf'}: ") and " SRDF file" in str(info.value)


def test_empty_reasons_lines_and_skipped_children(tmp_path, arm_tree):
    path, srdf = _srdf(tmp_path, "\n".join([
        '<disable_collisions link1="base" link2="l1"/>',
        '<passive_joint name="wheel_joint"/>',
        '<disable_default_collisions link="finger"/>',
        '<virtual_joint name="v" type="planar" parent_frame="w" child_link="base"/>',
        '<end_effector name="e" parent_link="flange" group="g"><tip link="finger"/></end_effector>',
        '<group name="g"><?vendor hint?><!-- the finger --><link name="finger"/><link name="base"/></group>',
    ]))
    assert [(d.reason, d.line) for d in srdf.disabled_collisions] == [("", 3)]
    assert [(p.name, p.reason, p.line) for p in srdf.passive_joints] == [("wheel_joint", "", 4)]
    assert [(r.name, r.reason, r.line) for r in srdf.default_disabled] == [("finger", "", 5)]
    assert srdf.virtual_joints[0].line == 6
    assert srdf.warnings == (f"{path}:7: <tip>: unknown element inside <end_effector>, skipped (known: none)",)
    assert group_joints(srdf, "g", arm_tree) == ("finger_joint",)  # the root link adds no joint
    assert [m.names for m in srdf.groups["g"].members] == [("finger",), ("base",)]


def test_a_string_with_leading_whitespace_is_xml_not_a_path():
    s = parse_srdf('\n  <robot name="r"><group name="g"><joint name="j1"/></group></robot>')
    assert s.source == "<srdf string>" and list(s.groups) == ["g"]


def test_external_entities_are_not_expanded(tmp_path, arm_tree):
    (tmp_path / "more.xml").write_text('<joint name="j2"/>')
    path = tmp_path / "mini.srdf"
    path.write_text(f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY more SYSTEM "{(tmp_path / "more.xml").as_uri()}">]>\n'
                    '<robot name="mini"><group name="g"><joint name="j1"/>&more;</group></robot>\n')
    srdf = parse_srdf(path)
    assert [m.names for m in srdf.groups["g"].members] == [("j1",)]
    assert group_joints(srdf, "g", arm_tree) == ("j1",)


def test_usable_states_are_those_of_existing_groups_on_independent_joints(tmp_path):
    from vkc_up.kinematics import load_urdf

    follower = ARM_URDF.replace('<limit lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>',
                                '<limit lower="0" upper="0.04" velocity="0.1" effort="1"/><mimic joint="j2"/></joint>')
    assert follower != ARM_URDF
    (tmp_path / "mini.urdf").write_text(follower)
    tree = load_urdf(tmp_path / "mini.urdf")
    states = [("home", "arm", "j1"), ("lost", "legs", "j1"), ("typo", "arm", "j9"), ("fixed", "arm", "tool_joint"),
              ("mimic", "arm", "finger_joint"), ("wheel", "arm", "wheel_joint")]
    body = '<group name="arm"><chain base_link="base" tip_link="flange"/></group>\n' + "\n".join(
        f'<group_state name="{n}" group="{g}"><joint name="j2" value="0"/><joint name="{j}" value="0.5"/>'
        "</group_state>" for n, g, j in states)
    _, srdf = _srdf(tmp_path, body)
    assert [s.name for s in usable_states(srdf, tree)] == ["home", "wheel"]


def test_a_default_disabled_link_the_urdf_lacks_and_a_nameless_robot(tmp_path, arm_tree):
    assert _refused(tmp_path, arm_tree, '<disable_default_collisions link="ghost"/>', used=()) == \
        "F:3: <disable_default_collisions>: link 'ghost' is not a link of the URDF"
    assert parse_srdf('<robot><group name="g"><joint name="j1"/></group></robot>').name == ""


def test_an_unknown_member_warning_lists_the_known_members(tmp_path):
    path, srdf = _srdf(tmp_path, '<group name="g"><member name="j1"/></group>')
    assert srdf.warnings == (f"{path}:3: <member>: unknown element inside <group>, skipped "
                             "(known: joint, link, chain, group)",)
