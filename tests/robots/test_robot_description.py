"""Robot files: the shipped robots load and husky_ur5e's file reproduces the model's constants; URDF
references (relative, pybullet_data:, package:// through ROS_PACKAGE_PATH); held joints, postures,
tool frames, collision overrides, limits; the reach model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vkc_up.kinematics import load_urdf, se3
from vkc_up.kinematics.models import husky_ur5e
from vkc_up.kinematics.models.husky_ur5e import ARM_JOINTS, EE_LINK, HOME, ROOT_LINK, TCP_LINK
from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS
from vkc_up.errors import RobotError
from vkc_up.robots import load_robot, shipped_robots
from vkc_up.robots.pairs import disabled_pairs
from vkc_up.robots.reach import base_ring, reach_model, reach_samples

REPO = Path(__file__).resolve().parents[2]
SHIPPED = ("husky_ur5e", "husky_ur5e_box", "panda", "kuka_iiwa")


def _robot_file(tmp_path, text, name="robot.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_shipped_robots_are_listed():
    assert set(SHIPPED) <= set(shipped_robots())


@pytest.mark.parametrize("name", SHIPPED)
def test_each_shipped_robot_loads_with_only_its_group_and_hand_movable(name):
    robot = load_robot(name)
    vkc = robot.vkc()
    assert vkc.joint_names == [*VIRTUAL_BASE_JOINTS, *robot.group, *robot.hand_joints]
    assert robot.dof == 3 + len(robot.group) >= 9
    assert set(robot.home) == set(robot.group)
    assert set(robot.held) == set(robot.tree.movable_joint_names) - set(robot.group)
    fingers = {n: robot.held[n] for n in robot.hand_joints}  # held open
    assert vkc.q == pytest.approx({**dict.fromkeys(VIRTUAL_BASE_JOINTS, 0.0), **robot.home, **fingers})


def _collision_signature(tree):
    out = {}
    for name, link in tree.links.items():
        sig = []
        for c in link.collisions:
            g = c.geometry
            size = (g.box.size if g.box is not None else [g.cylinder.radius, g.cylinder.length]
                    if g.cylinder is not None else [g.sphere.radius])
            sig.append((np.round(np.asarray(size, dtype=float), 12).tolist(), np.round(c.origin, 12).tolist()))
        out[name] = sig
    return out


@pytest.mark.parametrize("name, collision", [("husky_ur5e", "cylinder"), ("husky_ur5e_box", "box")])
def test_husky_file_reproduces_the_model_constants(name, collision):
    robot = load_robot(name)
    model = husky_ur5e(collision=collision)
    assert robot.group == ARM_JOINTS and robot.ee_link == EE_LINK and robot.base.link == ROOT_LINK
    assert robot.home == HOME and robot.held == {} and robot.base.z == 0.0
    assert _collision_signature(robot.planning_tree()) == _collision_signature(model)
    q = dict(zip(ARM_JOINTS, np.random.default_rng(3).uniform(-np.pi, np.pi, 6)))
    a, b = robot.planning_tree().fk(q), model.fk(q)
    assert set(a) == set(b) and max(np.abs(a[k] - b[k]).max() for k in a) == 0.0
    assert np.abs(b[EE_LINK] @ robot.tool.tcp - b[TCP_LINK]).max() < 1e-12
    # the committed URDF file of the same model gives the same tree
    stem = "husky_ur5e" if collision == "cylinder" else "husky_ur5e_box"
    f = load_urdf(REPO / "urdf" / f"{stem}.urdf").fk(q)
    assert max(np.abs(f[k] - a[k]).max() for k in a) < 1e-12


@pytest.mark.parametrize("name", SHIPPED)
def test_a_canonical_grasp_puts_the_tcp_and_approach_axis_where_it_says(name):
    """A grasp written for the canonical tool frame (x approach, y closing) carries over to each hand."""
    robot = load_robot(name)
    G = se3.xyz_rpy_to_matrix((0.01, 0.02, 0.3), (0.3, -0.2, 1.0))  # canonical tool frame in the attach link
    attach_T_ee = robot.tool.ee_grasp(G)
    tcp = attach_T_ee @ robot.tool.tcp
    assert np.abs(tcp[:3, 3] - G[:3, 3]).max() < 1e-12
    assert np.abs(tcp[:3, :3] @ np.asarray(robot.tool.approach) - G[:3, 0]).max() < 1e-12
    assert np.abs(tcp[:3, :3] @ np.asarray(robot.tool.closing) - G[:3, 1]).max() < 1e-12


@pytest.mark.parametrize("name", ["panda", "kuka_iiwa"])
def test_a_husky_grasp_carries_over_to_another_hand(name):
    husky, other = load_robot("husky_ur5e"), load_robot(name)
    grasp = se3.xyz_rpy_to_matrix((-0.2, 0.01, 0.0), (0.0, 0.1, 3.0))  # attach link -> husky EE
    assert np.abs(husky.tool.ee_grasp(husky.tool.tool_pose(grasp)) - grasp).max() < 1e-12
    carried = other.tool.ee_grasp(husky.tool.tool_pose(grasp))
    tcp_h, tcp_o = grasp @ husky.tool.tcp, carried @ other.tool.tcp
    assert np.abs(tcp_h[:3, 3] - tcp_o[:3, 3]).max() < 1e-12  # the TCP lands on the same point
    for axis in ("approach", "closing"):
        a_h = tcp_h[:3, :3] @ np.asarray(getattr(husky.tool, axis))
        a_o = tcp_o[:3, :3] @ np.asarray(getattr(other.tool, axis))
        assert np.abs(a_h - a_o).max() < 1e-12  # and the hand comes in along the same direction


def test_husky_canonical_grasp_is_the_authors_standoff():
    robot = load_robot("husky_ur5e")
    assert np.abs(robot.tool.ee_grasp(np.eye(4)) - se3.translation((-0.2, 0.0, 0.0))).max() < 1e-15


def test_held_joints_are_fixed_at_their_start_values_and_the_fingers_move():
    robot = load_robot("panda")
    tree = robot.planning_tree()
    assert tree.movable_joint_names == [*robot.group, "panda_finger_joint1"]
    full = robot.tree.fk({**robot.home, **robot.held})
    fixed = tree.fk({**robot.home, **robot.held})
    assert max(np.abs(full[k] - fixed[k]).max() for k in full) < 1e-12
    # finger 2 mimics finger 1: it follows its driver, not a held joint of its own
    assert robot.held == {"panda_finger_joint1": 0.04}
    assert tree.joints["panda_finger_joint2"].mimic.joint == "panda_finger_joint1"


def test_planning_tree_is_built_once_and_chains_work_on_copies():
    import dataclasses

    robot = load_robot("panda")
    tree = robot.planning_tree()
    assert robot.planning_tree() is tree
    before = {n: (j.type, j.origin.copy(), j.velocity) for n, j in tree.joints.items()}
    vkc = robot.vkc(base_pose=(1.0, 2.0, 0.5))
    assert vkc.robot is not tree
    vkc.robot.joints["panda_joint1"].velocity = 0.0  # the chain's copy, not the shared tree
    assert {n: (j.type, j.velocity) for n, j in tree.joints.items()} == {n: (t, v) for n, (t, _, v) in before.items()}
    assert all(np.array_equal(tree.joints[n].origin, o) for n, (_, o, _) in before.items())
    # a variant builds its own: without a hand the finger is held, fixed in the variant only
    narrow = dataclasses.replace(robot, hand=None, held={"panda_finger_joint1": 0.01})
    assert narrow.planning_tree() is not tree
    assert narrow.planning_tree().joints["panda_finger_joint1"].type == "fixed"
    assert tree.joints["panda_finger_joint1"].type == "prismatic"


def test_override_shapes_replace_or_add_and_visual_only_when_asked():
    panda = load_robot("panda")
    source = load_urdf(panda.urdf)
    assert len(panda.tree.links["panda_link0"].collisions) == len(source.links["panda_link0"].collisions) + 1
    assert len(panda.tree.links["panda_link0"].visuals) == len(source.links["panda_link0"].visuals) + 1
    box = load_robot("husky_ur5e_box")
    assert len(box.tree.links["base_link"].collisions) == 1
    assert len(box.tree.links["base_link"].visuals) == len(husky_ur5e().links["base_link"].visuals)


def test_limits_fill_velocity_and_defaults():
    kuka = load_robot("kuka_iiwa")
    assert kuka.planning_tree().joints["lbr_iiwa_joint_1"].velocity == 1.71
    assert kuka.rate_limits("lbr_iiwa_joint_1").velocity == 1.71
    assert kuka.rate_limits("lbr_iiwa_joint_1").acceleration is None
    husky = load_robot("husky_ur5e")
    lim = husky.rate_limits("ur_arm_elbow_joint")
    assert (lim.acceleration, lim.jerk) == (2.0, 20.0)
    assert husky.planning_tree().joints["ur_arm_elbow_joint"].velocity == 3.14  # the URDF's own


def test_mini_robot_with_srdf_group_states_and_disabled_pairs(tmp_path, arm_urdf, srdf_text):
    (tmp_path / "mini.srdf").write_text(srdf_text)
    path = _robot_file(tmp_path, "urdf: mini.urdf\nsrdf: mini.srdf\ngroup: arm\nee_link: flange\n"
                                 "base: {replaces: [wheel_joint]}\nstart: {finger_joint: 0.02}\n"
                                 "configurations: {tucked: {j1: 1.0, j2: 1.0}}\n")
    robot = load_robot(path)
    assert robot.name == "robot" and robot.group == ("j1", "j2") and robot.base.link == "base"
    assert robot.configurations == {"home": {"j1": 0.5, "j2": -0.25}, "tucked": {"j1": 1.0, "j2": 1.0}}
    assert robot.home == {"j1": 0.5, "j2": -0.25}  # the SRDF's "home" state
    assert robot.held == {"wheel_joint": 0.0, "finger_joint": 0.02}
    pairs = {(p.link1, p.link2): p.reason for p in disabled_pairs(robot)}
    assert pairs[("base", "l1")] == "srdf: Adjacent" and pairs[("l2", "finger")] == "srdf: Never"
    assert pairs[("l1", "l2")] == "adjacent"


def test_home_may_name_a_configuration_and_states_of_a_larger_group_are_restricted(tmp_path, arm_urdf, srdf_text):
    whole = ('<group_state name="open_up" group="whole"><joint name="j1" value="0.1"/>'
             '<joint name="j2" value="0.2"/><joint name="finger_joint" value="0.04"/></group_state>\n'
             '  <group_state name="part" group="whole"><joint name="j1" value="0.3"/>'
             '<joint name="finger_joint" value="0.01"/></group_state>\n  <end_effector')
    (tmp_path / "mini.srdf").write_text(srdf_text.replace("<end_effector", whole, 1))
    text = "urdf: mini.urdf\nsrdf: mini.srdf\ngroup: arm\nee_link: flange\nbase: {replaces: [wheel_joint]}\n"
    robot = load_robot(_robot_file(tmp_path, text + "home: open_up\n"))
    assert robot.configurations["open_up"] == {"j1": 0.1, "j2": 0.2}  # the arm's part of the whole's state
    assert "part" not in robot.configurations  # sets a joint outside the group and not all of the group
    assert robot.home == {"j1": 0.1, "j2": 0.2} and robot.held["finger_joint"] == 0.0
    with pytest.raises(RobotError, match="home: names configuration 'nope', which is none of home, open_up"):
        load_robot(_robot_file(tmp_path, text + "home: nope\n"))


def test_urdf_through_ros_package_path_and_relative(tmp_path, monkeypatch, arm_urdf):
    pkg = tmp_path / "ws" / "src" / "mini_description" / "urdf"
    pkg.mkdir(parents=True)
    (pkg / "mini.urdf").write_text(arm_urdf.read_text())
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ws" / "src"))
    other = tmp_path / "elsewhere"
    other.mkdir()
    robot = load_robot(_robot_file(other, "urdf: package://mini_description/urdf/mini.urdf\ngroup: [j1, j2]\n"
                                          "ee_link: flange\n"))
    assert robot.urdf == (pkg / "mini.urdf").resolve()
    robot = load_robot(_robot_file(other, "urdf: ../mini.urdf\ngroup: [j1, j2]\nee_link: flange\n", "rel.yaml"))
    assert robot.urdf == arm_urdf.resolve()


def test_package_mesh_through_ros_package_path(tmp_path, monkeypatch):
    meshes = tmp_path / "pkgs" / "mesh_pkg" / "meshes"
    meshes.mkdir(parents=True)
    (meshes / "part.stl").write_text("solid part\nendsolid part\n")
    urdf = tmp_path / "robot" / "r.urdf"
    urdf.parent.mkdir()
    urdf.write_text('<?xml version="0.0" ?><robot name="r"><link name="a"><collision><geometry>'
                    '<mesh filename="package://mesh_pkg/meshes/part.stl"/></geometry></collision></link></robot>')
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "pkgs"))
    tree = load_urdf(urdf)
    assert tree.links["a"].collisions[0].geometry.mesh.filename == str((meshes / "part.stl").resolve())


@pytest.mark.parametrize("rel", ["cube_small.urdf", "table/table.urdf", "franka_panda/panda.urdf",
                                 "kuka_iiwa/model.urdf", "xarm/xarm6_robot.urdf"])
def test_pybullet_data_urdfs_load(rel):
    import pybullet_data

    tree = load_urdf(f"{pybullet_data.getDataPath()}/{rel}")
    assert tree.links


@pytest.mark.parametrize("name", ["husky_ur5e", "panda", "kuka_iiwa"])
def test_reach_model_is_deterministic_and_gives_a_ring(name):
    robot = load_robot(name)
    a, b = reach_model(robot, samples=3000, seed=5), reach_model(robot, samples=3000, seed=5)
    assert a == b
    assert 0.7 < a.max_reach < 1.3
    r_min, r_max = base_ring((2.0, 1.0, 0.8), a)
    assert 0.0 <= r_min < r_max <= a.max_reach
    lo, hi = a.heights
    assert lo >= 0.0 and 1.2 < hi < 2.2
    assert "reach of" in a.summary()


def test_reach_model_refuses_a_height_out_of_reach():
    from vkc_up.errors import RobotError

    reach = reach_model(load_robot("panda"), samples=2000)
    with pytest.raises(RobotError, match=r"panda cannot reach height 3.00 m \(its TCP reaches 0.00\.\.1\.\d0 m\)"):
        base_ring((0.0, 0.0, 3.0), reach)


def test_reach_samples_read_backwards_give_the_base_pose_of_a_sample():
    import math

    samples = reach_samples(load_robot("husky_ur5e"), samples=4000, seed=3)
    k = 17
    base = np.array([1.2, -0.4, 0.7])
    c, s = math.cos(base[2]), math.sin(base[2])
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    target_pos = rz @ samples.tcp[k, :3, 3] + [base[0], base[1], 0.0]
    target_rot = rz @ samples.tcp[k, :3, :3]
    bases, arms, r = samples.matching(target_pos, target_rot, math.radians(10.0), 0.05)
    hit = [i for i, a in enumerate(arms) if np.array_equal(a, samples.q[k])]
    assert len(hit) == 1
    assert np.allclose(bases[hit[0]], base, atol=1e-9)
    assert r[hit[0]] == pytest.approx(float(np.hypot(*samples.tcp[k, :2, 3])))
    for b, rr in zip(bases, r):  # every match puts its TCP at the target's xy from its base
        assert np.hypot(*(target_pos[:2] - b[:2])) == pytest.approx(rr)
