"""The model generators: the written files in urdf/ are fresh, every model loads in PyBullet with the
expected joints, and each object's grasp transform puts the gripper's TCP on its attach link."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import UrdfError
from vkc_up.kinematics import VirtualKinematicChain, load_urdf, se3
from vkc_up.kinematics.models import (
    OBJECT_GENERATORS,
    URDF_DIR,
    default_models,
    husky_ur5e,
    model_path,
    object_model,
    write_models,
)
from vkc_up.kinematics.models.husky_ur5e import EE_LINK, HOME, TCP_LINK


def test_written_models_are_fresh(tmp_path):
    """Fails when a generator changed without `python -m vkc_up.kinematics.models` being re-run."""
    written = write_models(tmp_path)
    for stem, path in written.items():
        committed = URDF_DIR / f"{stem}.urdf"
        assert committed.is_file(), f"{committed} missing: run python -m vkc_up.kinematics.models"
        assert committed.read_text() == path.read_text(), f"{committed} is stale: run python -m vkc_up.kinematics.models"
    assert set(written) == {"husky_ur5e", "husky_ur5e_box", *OBJECT_GENERATORS}


def test_robot_base_collision_variants():
    """The default base collision is the authors' r 0.5 cylinder; "box" is the body + wheel envelope
    (same links, joints and kinematics); an unknown variant is a clear error."""
    import pybullet as p

    from vkc_up.kinematics.models import robot_model
    from vkc_up.kinematics.models.husky_ur5e import BOX_FOOTPRINT

    cyl, box = husky_ur5e(), husky_ur5e(collision="box")
    assert [c.geometry.cylinder.radius for c in cyl.links["base_link"].collisions] == [0.5]
    (c,) = box.links["base_link"].collisions
    assert c.geometry.cylinder is None
    assert np.allclose(c.geometry.box.size, BOX_FOOTPRINT)
    assert np.allclose(BOX_FOOTPRINT[:2], (0.9874, 0.6851))
    assert box.movable_joint_names == cyl.movable_joint_names
    assert np.allclose(box.fk(HOME)[EE_LINK], cyl.fk(HOME)[EE_LINK])
    cid = p.connect(p.DIRECT)
    try:
        widths = {}
        for stem in ("husky_ur5e", "husky_ur5e_box"):
            body = p.loadURDF(str(model_path(stem)), useFixedBase=True, physicsClientId=cid)
            idx = [p.getJointInfo(body, i, physicsClientId=cid)[12].decode()
                   for i in range(p.getNumJoints(body, physicsClientId=cid))].index("base_link")
            lo, hi = p.getAABB(body, idx, physicsClientId=cid)
            widths[stem] = (hi[0] - lo[0], hi[1] - lo[1])
        assert np.allclose(widths["husky_ur5e"], (1.0, 1.0), atol=0.02)
        assert np.allclose(widths["husky_ur5e_box"], BOX_FOOTPRINT[:2], atol=0.02)
    finally:
        p.disconnect(cid)
    with pytest.raises(UrdfError, match="collision"):
        robot_model("husky_ur5e", params={"collision": "sphere"})
    with pytest.raises(ValueError, match="sphere"):
        husky_ur5e(collision="sphere")


def test_models_load_in_pybullet_with_expected_joints():
    import pybullet as p

    cid = p.connect(p.DIRECT)
    try:
        for stem, tree in default_models().items():
            body = p.loadURDF(str(model_path(stem)), useFixedBase=True, physicsClientId=cid)
            n = p.getNumJoints(body, physicsClientId=cid)
            movable = [p.getJointInfo(body, i, physicsClientId=cid)[1].decode() for i in range(n)
                       if p.getJointInfo(body, i, physicsClientId=cid)[2] != p.JOINT_FIXED]
            assert movable == tree.movable_joint_names, stem
            assert n == len(tree.joints)
    finally:
        p.disconnect(cid)


def test_robot_limits_and_home_pose():
    tree = load_urdf(model_path("husky_ur5e"))
    assert len(tree.movable_joint_names) == 6
    for name in tree.movable_joint_names:
        j = tree.joints[name]
        assert (j.lower, j.upper) == (-np.pi, np.pi)
    assert [tree.joints[n].velocity for n in tree.movable_joint_names] == [3.14, 3.14, 3.14, 6.28, 6.28, 6.28]
    P = tree.fk(HOME)
    # arm base 0.13 + 0.225 above the ground, over the base's centre; EE above the body at home
    assert np.allclose(P["ur_arm_base"][:3, 3], [0.0812 - 0.08122, 0.0, 0.355], atol=1e-9)
    assert P[EE_LINK][2, 3] > 0.6
    # TCP 0.2 m along the EE's x axis
    rel = se3.inverse(P[EE_LINK]) @ P[TCP_LINK]
    assert np.allclose(rel[:3, 3], [0.2, 0.0, 0.0])


def test_home_pose_has_no_self_collision():
    import pybullet as p

    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(model_path("husky_ur5e")), useFixedBase=True, flags=p.URDF_USE_SELF_COLLISION,
                          physicsClientId=cid)
        index = {p.getJointInfo(body, i, physicsClientId=cid)[1].decode(): i for i in range(p.getNumJoints(body, physicsClientId=cid))}
        for name, value in HOME.items():
            p.resetJointState(body, index[name], value, physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)
        hits = [c for c in p.getContactPoints(body, body, physicsClientId=cid) if c[8] < -1e-4]
        assert hits == []
    finally:
        p.disconnect(cid)


@pytest.mark.parametrize("kind", ["cabinet", "drawer", "door", "stick", "cube"])
def test_grasp_puts_the_tcp_on_the_attach_link(kind):
    m = object_model(kind, name=f"{kind}_1")
    assert m.attach_link in m.tree.links and m.attach_link.startswith(f"{kind}_1_")
    if m.joint is not None:
        assert m.joint in m.tree.movable_joint_names
        assert set(m.states) == {"closed", "opened"}
        j = m.tree.joints[m.joint]
        assert all(j.lower <= v <= j.upper for v in m.states.values())
    else:
        assert m.tree.movable_joint_names == []
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME)
    v.add_object(m.name, m.tree)
    v.attach(m.name, m.attach_link, grasp=(m.grasp_xyz, m.grasp_quat))
    P = v.fk()
    tcp_in_attach = se3.inverse(P[m.attach_link]) @ P[TCP_LINK]
    expected = {"stick": [0.0, -0.5 + 0.1, 0.0]}.get(kind, [0.0, 0.0, 0.0])
    if kind == "door":
        expected = [0.0, 0.05, 0.0]
    assert np.allclose(tcp_in_attach[:3, 3], expected, atol=1e-3), (kind, tcp_in_attach[:3, 3])


def test_unknown_object_model():
    with pytest.raises(UrdfError, match="unknown object model 'sofa'"):
        object_model("sofa")
    with pytest.raises(UrdfError, match="object model 'cube'"):
        object_model("cube", colour="red")


def test_scene_tree_by_generator_name_or_path():
    from vkc_up.kinematics.models import robot_model, scene_tree

    t = scene_tree("cabinet", "cabinet0", {"height": 1.5})
    assert "cabinet0_cabinet_door_joint" in t.movable_joint_names
    assert scene_tree(str(model_path("drawer")), "drawer").movable_joint_names == ["drawer_base_drawer_joint"]
    assert scene_tree(str(model_path("drawer")), "d0").movable_joint_names == ["d0_drawer_base_drawer_joint"]
    assert robot_model("husky_ur5e").root == "base_footprint"
    with pytest.raises(UrdfError, match="generator parameters"):
        scene_tree(str(model_path("drawer")), "drawer", {"size": 1})
    with pytest.raises(UrdfError, match="does not exist"):
        scene_tree("no_such_model.urdf", "x")
