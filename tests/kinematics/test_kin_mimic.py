"""Mimic joints follow their drivers: FK, batch FK, Jacobians, export and PyBullet; they are not DoF;
bad mimic tags and unbounded limits (where the joint type allows them) are read as the URDF says."""

from __future__ import annotations

import numpy as np
import pytest
from kin_cases import GRIPPER

from vkc_up.errors import KinematicsError, UrdfError
from vkc_up.kinematics import load_urdf, to_urdf_string
from vkc_up.kinematics.urdf_io import read_mimic



@pytest.fixture
def tree():
    return load_urdf(GRIPPER)


def test_mimic_joints_are_not_degrees_of_freedom(tree):
    assert tree.movable_joint_names == ["wrist", "left_joint"]
    assert tree.mimic_joint_names == ["right_joint", "tip_joint"]
    assert tree.mimic_values({"left_joint": 0.03, "wrist": 0.5}) == pytest.approx(
        {"right_joint": -0.029, "tip_joint": 1.0})
    with pytest.raises(KinematicsError, match="'right_joint' mimics 'left_joint'"):
        tree.fk({"right_joint": 0.01})


def test_fk_moves_the_mimic_joint_with_its_driver(tree):
    poses = tree.fk({"left_joint": 0.03})
    assert poses["right"][:3, 3] == pytest.approx([0, -0.02 - 0.029, 0.05])
    assert poses["left"][:3, 3] == pytest.approx([0, 0.05, 0.05])
    assert tree.link_pose("right", {"left_joint": 0.03}) == pytest.approx(poses["right"])


def test_batch_fk_and_jacobian_follow_the_drivers(tree):
    rng = np.random.default_rng(0)
    Q = rng.uniform([-3, 0], [3, 0.04], (20, 2))
    batch = tree.fk_batch(Q, ["wrist", "left_joint"])
    for k in range(len(Q)):
        q = {"wrist": Q[k, 0], "left_joint": Q[k, 1]}
        single = tree.fk(q)
        assert all(np.abs(batch[n][k] - single[n]).max() < 1e-12 for n in single)
        J = tree.jacobian("tip", q, ["wrist", "left_joint"])
        h = 1e-7
        for c, name in enumerate(["wrist", "left_joint"]):
            dq = dict(q, **{name: q[name] + h})
            v = (tree.link_pose("tip", dq)[:3, 3] - tree.link_pose("tip", q)[:3, 3]) / h
            assert J[:3, c] == pytest.approx(v, abs=1e-5)


def test_export_keeps_the_mimic_tags(tree, tmp_path):
    text = to_urdf_string(tree)
    assert '<mimic joint="left_joint" multiplier="-1.0" offset="0.001"' in text.replace("'", '"')
    again = load_urdf(text)
    assert again.mimic_joint_names == tree.mimic_joint_names
    (tmp_path / "g.urdf").write_text(text)
    assert read_mimic(tmp_path / "g.urdf")["tip_joint"].multiplier == 2.0


def test_renamed_trees_keep_their_mimic_drivers(tree):
    r = tree.renamed("a_")
    assert r.joints["a_right_joint"].mimic.joint == "a_left_joint"


@pytest.mark.parametrize("mimic, message", [
    ('<mimic joint="nope"/>', "<urdf string>:16: joint 'tip_joint': <mimic> names joint 'nope', which does not exist"),
    ('<mimic multiplier="2"/>', "<urdf string>:16: joint 'tip_joint': <mimic> has no joint=..."),
    ('<mimic joint="wrist" offset="x"/>', ":16: joint 'tip_joint': <mimic> offset 'x' is not a finite number"),
    ('<mimic joint="right_joint"/>', "joint 'tip_joint' mimics joint 'right_joint', which is itself a mimic joint"),
])
def test_bad_mimic_tags_are_errors(mimic, message):
    text = GRIPPER.replace('<mimic joint="wrist" multiplier="2"/>', mimic)
    with pytest.raises(UrdfError) as err:
        load_urdf(text)
    assert message in str(err.value)


def test_a_bad_mimic_in_a_robot_file_exits_2_with_file_and_line(tmp_path, capsys):
    from vkc_up.cli import main

    (tmp_path / "g.urdf").write_text(GRIPPER.replace('<mimic joint="wrist" multiplier="2"/>', '<mimic joint="nope"/>'))
    (tmp_path / "g.yaml").write_text("urdf: g.urdf\ngroup: [wrist]\nee_link: palm\n")
    assert main(["robot", "check", str(tmp_path / "g.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{tmp_path / 'g.urdf'}:16: joint 'tip_joint': <mimic> names joint 'nope'" in err


def test_unbounded_limits_where_the_joint_type_allows():
    wrist = load_urdf(GRIPPER.replace('lower="-3" upper="3"', 'lower="-inf" upper="inf"')).joints["wrist"]
    assert wrist.type == "continuous" and wrist.lower is None and wrist.upper is None
    cont = load_urdf(GRIPPER.replace('name="wrist" type="revolute"', 'name="wrist" type="continuous"'))
    assert cont.joints["wrist"].lower is None and cont.joints["wrist"].upper is None
    for text, joint in ((GRIPPER.replace('lower="-3" upper="3"', 'lower="-inf" upper="3"'), "revolute joint 'wrist'"),
                        (GRIPPER.replace('lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>\n  <joint '
                                         'name="right_joint"', 'lower="0" upper="inf" velocity="0.1" effort="1"/>'
                                         '</joint>\n  <joint name="right_joint"'), "prismatic joint 'left_joint'")):
        with pytest.raises(UrdfError, match=f"{joint} has limits .*needs finite limits"):
            load_urdf(text)
