"""Bodies made in memory from a kinematic tree are the bodies loadURDF makes of the tree's URDF."""

from __future__ import annotations

import os

import numpy as np
import pybullet as pb
import pytest

from vkc_up.kinematics.urdf_io import load_urdf, write_urdf
from vkc_up.motion.scene_bodies import tree_mimic
from vkc_up.motion.tree_body import unsupported
from vkc_up.motion.world import World

_LINK = """<link name="{name}"><inertial><mass value="{mass}"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  <visual><geometry>{geom}</geometry><material name="{material}"/></visual>
  <collision><geometry>{geom}</geometry></collision></link>"""

_URDF = """<robot name="probe">
  <material name="red"><color rgba="0.8 0.1 0.1 1"/></material>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base"><inertial><origin xyz="0.01 -0.02 0.03" rpy="0 0 0.3"/><mass value="3"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.4 0.3 0.2"/></geometry>
      <material name="tint"><color rgba="0.2 0.7 0.3 1"/></material></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.4 0.3 0.2"/></geometry></collision>
    <collision><origin xyz="0.25 0 0.05" rpy="0.1 0.2 0.3"/><geometry><sphere radius="0.05"/></geometry>
    </collision></link>
  {links}
  <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.3" rpy="0.3 -0.2 1.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="arm"/><child link="wheel"/>
    <origin xyz="0.2 0.05 0" rpy="1.5707963267948966 0 0"/><axis xyz="0.6 0 0.8"/>
    <limit effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="rod"/>
    <origin xyz="0 0.1 0.25" rpy="0 0.4 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.3" effort="1" velocity="1"/></joint>
  <joint name="follow" type="prismatic"><parent link="rod"/><child link="finger"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="0.2" effort="1" velocity="1"/>
    <mimic joint="slide" multiplier="-0.5" offset="0.01"/></joint>
  <joint name="mount" type="fixed"><parent link="arm"/><child link="cap"/>
    <origin xyz="-0.1 0 0.2" rpy="0 0 -0.7"/></joint>
</robot>"""


@pytest.fixture
def tree(tmp_path):
    links = [("arm", "<box size=\"0.3 0.08 0.06\"/>", "red"), ("wheel", "<sphere radius=\"0.07\"/>", "grey"),
             ("rod", "<cylinder radius=\"0.03\" length=\"0.4\"/>", "grey"),
             ("finger", "<box size=\"0.02 0.02 0.08\"/>", "red"),
             ("cap", "<box size=\"0.05 0.06 0.03\"/>", "grey")]
    body = "\n".join(_LINK.format(name=n, mass=0.5, geom=g, material=m) for n, g, m in links)
    path = tmp_path / "probe.urdf"
    path.write_text(_URDF.format(links=body))
    return load_urdf(path)


@pytest.fixture
def bodies(tree, tmp_path):
    """The tree loaded from its exported URDF and made in memory, side by side in one world."""
    write_urdf(tree, tmp_path / "out" / "probe.urdf")
    world = World()
    pose = dict(position=(0.3, -0.2, 0.1), orientation=(0.0, 0.0, 0.2588190451025207, 0.9659258262890683))
    loaded = world.add_urdf("loaded", tmp_path / "out" / "probe.urdf", mimic=tree_mimic(tree),
                            self_collision=True, **pose)
    made = world.add_tree("made", tree, mimic=tree_mimic(tree), self_collision=True, **pose)
    yield world, loaded, made
    world.close()


def test_the_probe_tree_is_made_in_memory(tree):
    assert unsupported(tree) is None


def test_tables_come_from_the_model(bodies):
    """Names, limits and mimic followers of the made body are the loaded body's (PyBullet names a
    made body's links ``link<i>`` and gives it no limits: they come from the tree)."""
    _, loaded, made = bodies
    for field in ("link_index", "joints", "joint_type", "limits", "parent", "child_joint_type",
                  "joint_names", "ranges", "mimic", "lever", "dof_order"):
        assert getattr(made, field) == getattr(loaded, field), field
    assert made.limits["spin"] == (-np.pi, np.pi)
    assert made.ranges[made.mimic["follow"][0]] == (-0.2, 0.2)


def _configurations(bodies, count: int, rng):
    """Set both bodies to ``count`` random joint vectors within the limits, one after the other."""
    world, loaded, made = bodies
    names = list(loaded.joints)
    for _ in range(count):
        q = [rng.uniform(*loaded.limits[n]) for n in names]
        world.set_q_array(loaded, names, q)
        world.set_q_array(made, names, q)
        yield


def test_link_poses_agree_for_random_configurations(bodies):
    world, loaded, made = bodies
    worst = 0.0
    for _ in _configurations(bodies, 200, np.random.default_rng(7)):
        for link in loaded.link_refs:
            (pa, qa), (pm, qm) = world.link_pose(loaded, link), world.link_pose(made, link)
            worst = max(worst, float(np.max(np.abs(pa - pm))), float(np.max(np.abs(qa - qm))))
    assert worst <= 1e-9


def test_collision_shapes_and_bounding_boxes_agree(bodies):
    world, loaded, made = bodies
    c = world.cid
    for _ in _configurations(bodies, 20, np.random.default_rng(3)):
        for link in loaded.link_refs:
            shapes = [pb.getCollisionShapeData(b.uid, link, physicsClientId=c) for b in (loaded, made)]
            strip = [[(s[1], s[2], s[3], s[5], s[6]) for s in data] for data in shapes]
            assert strip[0] == strip[1] and strip[0], link
            assert pb.getAABB(loaded.uid, link, physicsClientId=c) == pb.getAABB(made.uid, link, physicsClientId=c)
            # mass and inertial frame (the link frames PyBullet keeps); the inertia diagonal, which
            # only dynamics read, is Bullet's estimate from the shapes, to a rounding step
            dyn = [pb.getDynamicsInfo(b.uid, link, physicsClientId=c) for b in (loaded, made)]
            assert [(d[0], d[3], d[4]) for d in dyn[:1]] == [(d[0], d[3], d[4]) for d in dyn[1:]]


def test_distances_to_a_probe_agree(bodies):
    """The shapes are the same geometry: the closest points to a box moved around them agree."""
    world, loaded, made = bodies
    c = world.cid
    probe = world.add_box("probe", (0.05, 0.1, 0.07), (0.5, 0.0, 0.3))
    rng = np.random.default_rng(11)
    for _ in _configurations(bodies, 30, rng):
        pb.resetBasePositionAndOrientation(probe.uid, rng.uniform([-0.2, -0.6, 0.0], [0.9, 0.4, 0.7]),
                                           (0, 0, 0, 1), physicsClientId=c)
        for link in loaded.link_refs:
            d = [[p[8] for p in pb.getClosestPoints(b.uid, probe.uid, 0.5, link, -1, physicsClientId=c)]
                 for b in (loaded, made)]
            assert d[0] == d[1], link


def test_visual_shapes_and_colours_agree(bodies):
    world, loaded, made = bodies
    shapes = [pb.getVisualShapeData(b.uid, physicsClientId=world.cid) for b in (loaded, made)]
    strip = [[(s[1], s[2], s[3], os.path.realpath(s[4].decode()) if s[4] else "", s[5], s[6], s[7])
              for s in data] for data in shapes]
    assert strip[0] == strip[1]
    assert any(np.allclose(s[7], (0.2, 0.7, 0.3, 1.0), atol=1e-6) for s in shapes[1])  # stored as float


def test_unsupported_names_the_link():
    from vkc_up.kinematics.models import scene_tree
    from vkc_up.robots import task_robot

    def chain(robot):
        return task_robot(robot, {}).vkc(base_pose=(0.0, 0.0, 0.0)).tree

    assert "link 'ur_arm_upper_arm_link' has a cylinder among 2" in unsupported(chain("husky_ur5e"))
    assert "link 'panda_link0' has the collision mesh" in unsupported(chain("panda"))
    assert "link 'stick0_stick_link' is a compound" in unsupported(scene_tree("stick", "stick0", {}))
    assert unsupported(scene_tree("cube", "marker0", {})) is None


def test_the_session_writes_no_urdf_for_the_cube_and_the_tables(tmp_path):
    from vkc_up.motion.session import MotionSession
    from vkc_up.scene.generators import arena

    with MotionSession(arena(), workdir=tmp_path / "work") as session:
        session.attach("marker0")
        session.detach("marker0")
        written = sorted(p.name for p in (tmp_path / "work").iterdir())
    assert written and all(n.startswith(("vkc_", "object_stick0", "object_cabinet0")) for n in written), written
