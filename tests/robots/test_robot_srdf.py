"""SRDF parsing: groups (joints, links, chains, subgroups, virtual joints), end effectors, disabled pairs,
group states, MoveIt 2's default-disabled links and enabled pairs; unknown elements and unused groups
that do not fit as warnings; resolution of groups to joint lists; errors naming the file, line and element."""

from __future__ import annotations

import pytest

from vkc_up.errors import RobotError
from vkc_up.robots.srdf import group_joints, parse_srdf, validate_srdf



def _write(tmp_path, text, name="mini.srdf"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_parse_reads_every_element(tmp_path, srdf_text):
    s = parse_srdf(_write(tmp_path, srdf_text))
    assert s.name == "mini"
    assert list(s.groups) == ["arm", "hand", "by_joints", "whole"]
    chain = s.groups["arm"].members[0]
    assert (chain.kind, chain.names, chain.line) == ("chain", ("base", "flange"), 5)
    assert [m.kind for m in s.groups["whole"].members] == ["group", "group", "joint"]
    assert s.group_states[0].name == "home" and s.group_states[0].as_dict() == {"j1": 0.5, "j2": -0.25}
    ee = s.end_effectors[0]
    assert (ee.name, ee.parent_link, ee.group, ee.parent_group) == ("gripper", "flange", "hand", "arm")
    assert [(d.link1, d.link2, d.reason) for d in s.disabled_collisions] == [
        ("base", "l1", "Adjacent"), ("l2", "finger", "Never")]
    v = s.virtual_joints[0]
    assert (v.name, v.type, v.parent_frame, v.child_link) == ("odom", "planar", "odom", "base")


def test_groups_resolve_to_ordered_movable_joints(tmp_path, arm_tree, srdf_text):
    s = parse_srdf(_write(tmp_path, srdf_text))
    validate_srdf(s, arm_tree)
    assert group_joints(s, "arm", arm_tree) == ("j1", "j2")  # the chain, base to tip
    assert group_joints(s, "hand", arm_tree) == ("finger_joint",)  # a link: its parent joint
    assert group_joints(s, "by_joints", arm_tree) == ("j2", "j1")  # document order, fixed joint dropped
    assert group_joints(s, "whole", arm_tree) == ("j1", "j2", "finger_joint")  # subgroups, each joint once


def test_a_string_with_a_version_0_header_parses():
    s = parse_srdf('<?xml version="0.0" ?>\n<robot name="r"><group name="g"><joint name="j1"/></group></robot>')
    assert list(s.groups) == ["g"] and s.source == "<srdf string>"


@pytest.mark.parametrize("body, message", [
    ('<group name="arm"><chain base_link="base" tip_link="x"/></group>',
     ':3: <group name="arm">: chain tip \'x\' is not a link of the URDF'),
    ('<group name="arm"><chain base_link="l2" tip_link="l1"/></group>',
     ":3: <group name=\"arm\">: chain tip 'l1' is not below chain base 'l2'"),
    ('<group name="arm">\n<joint name="nope"/></group>', ":4: <group name=\"arm\">: joint 'nope' is not a joint"),
    ('<group name="a"><group name="b"/></group><group name="b"><group name="a"/></group>',
     "subgroups form a cycle"),
    ('<disable_collisions link1="base" link2="ghost" reason="Never"/>',
     ":3: <disable_collisions>: link 'ghost' is not a link of the URDF"),
    ('<end_effector name="e" parent_link="flange" group="none"/>',
     ':3: <end_effector name="e">: group \'none\' is not a group'),
    ('<group name="g"><joint name="j1"/></group><group_state name="s" group="g"><joint name="q" value="1"/>'
     '</group_state>', ':3: <group_state name="s">: joint \'q\' is not a joint of the URDF'),
])
def test_names_the_urdf_lacks_are_errors_with_file_and_line(tmp_path, arm_tree, body, message):
    path = _write(tmp_path, f'<?xml version="1.0"?>\n<robot name="mini">\n{body}\n</robot>\n')
    with pytest.raises(RobotError) as err:
        validate_srdf(parse_srdf(path), arm_tree)
    assert str(err.value).startswith(str(path) + ":")
    assert message in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("body, message", [
    ('<group name="arm"><chain base_link="base"/></group>', ":3: <chain>: missing attribute 'tip_link'"),
    ('<group name="arm"><joint name="j1" valu="1"/></group>', "unknown attribute 'valu' (known: name)"),
    ('<group_state name="s" group="g"><joint name="j1" value="1 2"/></group_state>',
     ":3: <joint name=\"j1\">: value '1 2' is not one number"),
    ('<virtual_joint name="v" type="prismatic" parent_frame="w" child_link="base"/>',
     "type 'prismatic' is not one of fixed, planar, floating"),
    ('<group name="g"/>\n<group name="g"/>', ":4: <group name=\"g\">: a second group of this name (first at line 3)"),
])
def test_malformed_elements_are_errors_with_file_and_line(tmp_path, body, message):
    path = _write(tmp_path, f'<?xml version="1.0"?>\n<robot name="mini">\n{body}\n</robot>\n')
    with pytest.raises(RobotError) as err:
        parse_srdf(path)
    assert str(err.value).startswith(f"{path}:") and message in str(err.value)


def test_not_xml_and_missing_file(tmp_path):
    with pytest.raises(RobotError, match="not valid XML"):
        parse_srdf(_write(tmp_path, "<robot><group></robot>"))
    with pytest.raises(RobotError, match="does not exist"):
        parse_srdf(tmp_path / "none.srdf")
    with pytest.raises(RobotError, match="root element is <robt>"):
        parse_srdf(_write(tmp_path, "<robt/>"))


PR2_LIKE = """<?xml version="1.0"?>
<robot name="mini">
  <virtual_joint name="world_joint" type="planar" parent_frame="odom_combined" child_link="base"/>
  <group name="base">
    <joint name="world_joint"/>
  </group>
  <group name="arm"><chain base_link="base" tip_link="flange"/></group>
  <group name="whole_body"><group name="base"/><group name="arm"/></group>
  <group name="other_robot"><chain base_link="base" tip_link="left_gripper"/></group>
  <group_state name="wave" group="other_robot"><joint name="left_joint" value="1"/></group_state>
  <end_effector name="left" parent_link="left_wrist" group="other_robot"/>
  <gripper name="g">
    <finger link="finger"/>
  </gripper>
  <group name="hand"><link name="finger"/><unknown_member name="x"/></group>
  <passive_joint name="world_joint"/>
  <disable_default_collisions link="finger" reason="Default"/>
  <enable_collisions link1="finger" link2="base" reason="User"/>
</robot>
"""


def test_a_group_may_name_the_virtual_joint(tmp_path, arm_tree):
    s = parse_srdf(_write(tmp_path, PR2_LIKE))
    assert group_joints(s, "base", arm_tree) == ()  # the virtual planar base stands for it
    assert group_joints(s, "whole_body", arm_tree) == ("j1", "j2")
    assert [p.name for p in s.passive_joints] == ["world_joint"]


def test_unused_groups_that_do_not_fit_are_warnings_used_ones_errors(tmp_path, arm_tree):
    path = _write(tmp_path, PR2_LIKE)
    s = parse_srdf(path)
    warnings = validate_srdf(s, arm_tree, used=("arm",))
    assert any(w.startswith(f"{path}:9: <group name=\"other_robot\">: chain tip 'left_gripper' is not a link")
               and "not used: skipped" in w for w in warnings)
    assert any(f"{path}:10: <group_state name=\"wave\">" in w for w in warnings)
    assert any(f"{path}:11: <end_effector name=\"left\">" in w for w in warnings)
    with pytest.raises(RobotError, match=":9: <group name=\"other_robot\">: chain tip 'left_gripper'"):
        validate_srdf(s, arm_tree, used=("other_robot",))
    with pytest.raises(RobotError, match="other_robot"):
        validate_srdf(s, arm_tree)  # nothing said about use: every group strictly


def test_unknown_elements_are_skipped_with_a_warning_naming_element_and_line(tmp_path, arm_tree):
    path = _write(tmp_path, PR2_LIKE)
    s = parse_srdf(path)
    assert f"{path}:12: <gripper>: unknown element inside <robot>, skipped" in s.warnings[0]
    assert f"{path}:15: <unknown_member>: unknown element inside <group>, skipped" in s.warnings[1]
    assert group_joints(s, "hand", arm_tree) == ("finger_joint",)


def test_moveit2_default_disabled_links_and_enabled_pairs(tmp_path, arm_tree):
    from vkc_up.robots.sections import srdf_disabled_pairs

    s = parse_srdf(_write(tmp_path, PR2_LIKE))
    assert [(r.name, r.reason) for r in s.default_disabled] == [("finger", "Default")]
    assert [(e.link1, e.link2) for e in s.enabled_collisions] == [("finger", "base")]
    pairs = {frozenset(p[:2]): p[2] for p in srdf_disabled_pairs(s, arm_tree)}
    # finger against every link with geometry, but base: enable_collisions wins
    assert pairs == {frozenset(("finger", "l1")): "Default", frozenset(("finger", "l2")): "Default"}


def test_a_bad_default_disabled_link_is_an_error_with_file_and_line(tmp_path, arm_tree):
    path = _write(tmp_path, '<?xml version="1.0"?>\n<robot name="m">\n<disable_default_collisions link="ghost"/>\n'
                            '</robot>\n')
    with pytest.raises(RobotError, match=r"mini.srdf:3: <disable_default_collisions>: link 'ghost' is not a link"):
        validate_srdf(parse_srdf(path), arm_tree, used=())
