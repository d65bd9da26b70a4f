"""The virtual kinematic chain: FK equivalence with the original composition (numpy, 1,000 random joint
vectors, 1e-9; PyBullet on the exported URDF, 1e-6), Jacobians, attach / detach round trips (nested
too), joint counts of the exported URDF in PyBullet and yourdfpy, and the attach errors."""

from __future__ import annotations

import numpy as np
import pytest
from kin_cases import BUILDERS, cabinet_vkc, random_q, stick_cube_vkc, yaw_pose

from vkc_up.errors import KinematicsError
from vkc_up.kinematics import (
    VIRTUAL_BASE_JOINTS,
    JointMap,
    VirtualKinematicChain,
    load_urdf,
    se3,
)
from vkc_up.kinematics.models import cabinet, cube, husky_ur5e, stick
from vkc_up.kinematics.models.husky_ur5e import ARM_JOINTS, EE_LINK, HOME

N_NUMPY = 1000
N_PYBULLET = 1000


def _planar_batch(Q):
    N = Q.shape[0]
    T = np.tile(np.eye(4), (N, 1, 1))
    c, s = np.cos(Q[:, 2]), np.sin(Q[:, 2])
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
    T[:, 0, 3], T[:, 1, 3] = Q[:, 0], Q[:, 1]
    return T


def _composition(v, Q):
    """World poses of every robot and object link in the *original* composition, computed without the
    VKC tree: the robot's own tree on a planar base pose, each object's own (non-inverted) tree at the
    object's joint values (the VKC values times the joint map's sign), placed so that its attach link
    sits at the attachment transform from the link that holds it."""
    jm = v.joint_map()
    col = {n: i for i, n in enumerate(v.joint_names)}
    robot = v.robot
    poses = dict(robot.fk_batch(Q[:, [col[n] for n in robot.movable_joint_names]], robot.movable_joint_names,
                                base=_planar_batch(Q[:, :3])))
    for name in v.attached:
        att = v.attachment(name)
        tree = v.object_tree(name)
        names = tree.movable_joint_names
        q_obj = np.stack([Q[:, col[n]] * jm.joints[n].sign for n in names], axis=1) if names else np.zeros((len(Q), 0))
        A = poses[att.parent_link] @ att.joint.origin
        if att.joint.movable:
            A = A @ att.joint.motion(Q[:, col[att.joint.name]])
        rel = tree.fk_batch(q_obj, names)[att.attach_link]
        base = A @ se3.inverse(rel)
        poses.update(tree.fk_batch(q_obj, names, base=base))
    return poses


@pytest.mark.parametrize("case", list(BUILDERS))
def test_fk_equivalence_numpy(case):
    v, _ = BUILDERS[case]()
    rng = np.random.default_rng(10)
    Q = random_q(v, rng, N_NUMPY)
    P = v.fk_batch(Q)
    C = _composition(v, Q)
    links = [n for n in C]
    assert len(links) == len(v.robot.links) + sum(len(v.object_tree(o).links) for o in v.attached)
    err = max(np.abs(P[k] - C[k]).max() for k in links)
    print(f"{case}: max numpy pose error {err:.2e}")
    assert err < 1e-9, f"{case}: max pose error {err}"


def test_joint_names_and_order():
    v, models = cabinet_vkc()
    assert v.joint_names == [*VIRTUAL_BASE_JOINTS, *ARM_JOINTS, "cabinet_cabinet_door_joint"]
    assert v.tip_link == "cabinet_base_link"
    v2, _ = stick_cube_vkc()
    assert v2.joint_names == [*VIRTUAL_BASE_JOINTS, *ARM_JOINTS]
    assert v2.tip_link == "cube_base_link"
    v3, _ = stick_cube_vkc(cube_joint="revolute")
    assert v3.joint_names == [*VIRTUAL_BASE_JOINTS, *ARM_JOINTS, "cube_attach_joint"]
    assert v3.joint_map().joints["cube_attach_joint"].owner == "attachment:cube"


def test_revolute_attachment_fk_equivalence():
    v, _ = stick_cube_vkc(cube_joint="revolute")
    Q = random_q(v, np.random.default_rng(11), 300)
    P, C = v.fk_batch(Q), _composition(v, Q)
    assert max(np.abs(P[k] - C[k]).max() for k in C) < 1e-9


def test_grasp_snaps_ee_to_the_grasp_transform():
    v, models = cabinet_vkc()
    m = models["cabinet"]
    P = v.fk()
    # attach link -> EE equals the grasp: the TCP sits on the handle
    rel = se3.inverse(P[m.attach_link]) @ P[EE_LINK]
    assert np.abs(rel - m.grasp).max() < 1e-12
    assert np.linalg.norm(P["gripper_tcp_link"][:3, 3] - P[m.attach_link][:3, 3]) < 1e-12


@pytest.mark.parametrize("case", list(BUILDERS))
def test_jacobian_matches_finite_differences(case):
    v, _ = BUILDERS[case]()
    rng = np.random.default_rng(12)
    h = 1e-6
    for row in random_q(v, rng, 10):
        q = dict(zip(v.joint_names, row))
        for link in (v.tip_link, EE_LINK):
            J = v.jacobian(link, q)
            assert J.shape == (6, len(v.joint_names))
            for i, n in enumerate(v.joint_names):
                qp, qm = dict(q), dict(q)
                qp[n] += h
                qm[n] -= h
                Tp, Tm = v.link_pose(link, qp), v.link_pose(link, qm)
                fd = np.concatenate([(Tp[:3, 3] - Tm[:3, 3]) / (2 * h), se3.rotation_log(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)])
                assert np.abs(J[:, i] - fd).max() < 1e-6, (link, n)


@pytest.fixture(scope="module")
def bullet():
    import pybullet as p

    cid = p.connect(p.DIRECT)
    yield p, cid
    p.disconnect(cid)


@pytest.mark.parametrize("case", list(BUILDERS))
def test_exported_urdf_matches_in_pybullet(case, tmp_path, bullet):
    """PyBullet computes link states in single precision (errors grow ~1e-7 per metre from the origin),
    so the base is sampled within +-3 m here; the numpy test covers the full +-10 m range."""
    p, cid = bullet
    v, _ = BUILDERS[case]()
    jm = v.to_urdf(tmp_path / "vkc.urdf")
    assert (tmp_path / "vkc.json").is_file()
    assert JointMap.load(tmp_path / "vkc.json").joint_names == v.joint_names == jm.joint_names
    body = p.loadURDF(str(tmp_path / "vkc.urdf"), useFixedBase=True, physicsClientId=cid)
    n = p.getNumJoints(body, physicsClientId=cid)
    info = [p.getJointInfo(body, i, physicsClientId=cid) for i in range(n)]
    index = {i[1].decode(): i[0] for i in info}
    movable = [i[1].decode() for i in info if i[2] != p.JOINT_FIXED]
    robot_dof = len(v.robot.movable_joint_names)
    object_dof = sum(len(v.object_tree(o).movable_joint_names) for o in v.attached)
    assert len(movable) == robot_dof + 3 + object_dof == len(v.joint_names)
    assert sorted(movable) == sorted(v.joint_names)
    assert p.getBodyInfo(body, physicsClientId=cid)[0].decode() == "world"
    rng = np.random.default_rng(13)
    Q = random_q(v, rng, N_PYBULLET, base_range=3.0)
    P = v.fk_batch(Q)
    err = 0.0
    cols = [index[name] for name in v.joint_names]
    links = list(range(n))
    children = [i[12].decode() for i in info]
    for k, row in enumerate(Q):
        p.resetJointStatesMultiDof(body, cols, [[x] for x in row], physicsClientId=cid)
        states = p.getLinkStates(body, links, computeForwardKinematics=True, physicsClientId=cid)
        for child, state in zip(children, states):
            T = se3.pose_to_matrix(state[4], state[5])
            err = max(err, np.abs(T - P[child][k]).max())
    print(f"{case}: max PyBullet pose error {err:.2e}")
    assert err < 1e-6, f"{case}: PyBullet pose error {err}"
    p.removeBody(body, physicsClientId=cid)


@pytest.mark.parametrize("case", list(BUILDERS))
def test_exported_urdf_loads_in_yourdfpy_and_our_loader(case, tmp_path):
    import yourdfpy

    v, _ = BUILDERS[case]()
    v.to_urdf(tmp_path / "vkc.urdf")
    u = yourdfpy.URDF.load(str(tmp_path / "vkc.urdf"), build_scene_graph=False, load_meshes=False)
    assert u.validate()
    assert sorted(u.actuated_joint_names) == sorted(v.joint_names)
    assert len(u.actuated_joint_names) == 6 + 3 + sum(len(v.object_tree(o).movable_joint_names) for o in v.attached)
    back = load_urdf(tmp_path / "vkc.urdf")
    q = dict(zip(v.joint_names, random_q(v, np.random.default_rng(14), 1)[0]))
    a, b = v.fk(q), back.fk(q)
    assert max(np.abs(a[k] - b[k]).max() for k in a) < 1e-9
    # yourdfpy's own forward kinematics on the exported file agrees with ours
    g = yourdfpy.URDF.load(str(tmp_path / "vkc.urdf"), build_scene_graph=True, load_meshes=False)
    for row in random_q(v, np.random.default_rng(15), 10):
        q = dict(zip(v.joint_names, row))
        g.update_cfg([q[n] for n in g.actuated_joint_names])
        P = v.fk(q)
        assert max(np.abs(g.get_transform(link, "world") - P[link]).max() for link in P) < 1e-9
    # every link's geometry is kept
    for name, link in v.tree.links.items():
        assert len(back.links[name].collisions) == len(link.collisions)
        assert len(back.links[name].visuals) == len(link.visuals)


def _max_diff(a, b):
    assert set(a) == set(b)
    return max(np.abs(a[k] - b[k]).max() for k in a)


def test_attach_then_detach_leaves_object_in_place():
    m = cabinet()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME, base_pose=(0.5, -0.2, 0.3))
    v.add_object("cabinet", m.tree, pose=yaw_pose(1.5, 0.3, 0.0, np.pi), q={m.joint: -0.7})
    before = v.object_link_poses("cabinet")
    v.attach("cabinet", m.attach_link)  # achieved pose: nothing moves
    assert _max_diff(before, v.object_link_poses("cabinet")) < 1e-12
    assert v.q["cabinet_cabinet_door_joint"] == pytest.approx(0.7)
    assert v.detach("cabinet") == ["cabinet"]
    assert v.attached == [] and v.joint_names == [*VIRTUAL_BASE_JOINTS, *ARM_JOINTS]
    assert _max_diff(before, v.object_link_poses("cabinet")) < 1e-12
    assert v.object_joint_values("cabinet") == pytest.approx({m.joint: -0.7})


def test_detach_after_motion_puts_articulated_object_under_the_world_at_its_current_pose():
    v, models = cabinet_vkc()
    q = v.q
    q["virtual_base_x"] += 0.2
    q["cabinet_cabinet_door_joint"] = 1.1  # VKC convention: the door at -1.1
    v.set_joint_values(q)
    moved = v.object_link_poses("cabinet")
    root_pose = v.fk()["cabinet_base_link"]
    v.detach("cabinet")
    assert v.object_joint_values("cabinet") == pytest.approx({"cabinet_cabinet_door_joint": -1.1})
    assert np.abs(v.object_pose("cabinet") - root_pose).max() < 1e-12
    # back under the world with its own, non-inverted tree
    tree = v.object_tree("cabinet")
    assert tree.root == "cabinet_base_link"
    assert _max_diff(moved, tree.fk({"cabinet_cabinet_door_joint": -1.1}, v.object_pose("cabinet"))) < 1e-12


def test_nested_attach_detach_round_trip():
    s, c = stick(), cube()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME)
    v.add_object("stick", s.tree, pose=yaw_pose(0.8, 0.5, 0.8, -1.57))
    v.add_object("cube", c.tree, pose=yaw_pose(1.0, 1.2, 0.04, 0.3))
    stick0, cube0 = v.object_link_poses("stick"), v.object_link_poses("cube")
    v.attach("stick", s.attach_link)
    att = v.attach("cube", c.attach_link)
    assert att.parent_link == "stick_base_link"  # through the stick
    assert v.attached == ["stick", "cube"]
    assert _max_diff(stick0, v.object_link_poses("stick")) < 1e-12
    assert _max_diff(cube0, v.object_link_poses("cube")) < 1e-12
    # move the chain: both ride along, the cube rigidly with the stick
    q = v.q
    q["virtual_base_yaw"] = 0.4
    q["ur_arm_elbow_joint"] += 0.3
    v.set_joint_values(q)
    moved_stick, moved_cube = v.object_link_poses("stick"), v.object_link_poses("cube")
    rel_before = se3.inverse(stick0["stick_base_link"]) @ cube0["cube_base_link"]
    rel_after = se3.inverse(moved_stick["stick_base_link"]) @ moved_cube["cube_base_link"]
    assert np.abs(rel_before - rel_after).max() < 1e-12
    # detaching the stick pops the cube first, then the stick; both stay where they are
    assert v.detach("stick") == ["cube", "stick"]
    assert v.attached == [] and v.tip_link == EE_LINK
    assert _max_diff(moved_stick, v.object_link_poses("stick")) < 1e-12
    assert _max_diff(moved_cube, v.object_link_poses("cube")) < 1e-12
    # and attach / detach of the inner one alone
    v.attach("stick", s.attach_link)
    v.attach("cube", c.attach_link)
    assert v.detach("cube") == ["cube"]
    assert v.attached == ["stick"] and v.tip_link == "stick_base_link"
    assert _max_diff(moved_cube, v.object_link_poses("cube")) < 1e-12


def test_names_are_stable_across_rebuilds(tmp_path):
    v1, _ = cabinet_vkc()
    v2, _ = cabinet_vkc()
    v1.detach("cabinet")
    v1.attach("cabinet", "cabinet_handle_link")
    assert v1.joint_names == v2.joint_names
    assert set(v1.tree.links) == set(v2.tree.links)
    assert set(v1.tree.joints) == set(v2.tree.joints)


def test_joint_map_conversions():
    v, _ = cabinet_vkc()
    jm = v.joint_map()
    e = jm.joints["cabinet_cabinet_door_joint"]
    assert (e.owner, e.source, e.sign, e.lower, e.upper) == ("cabinet", "cabinet_cabinet_door_joint", -1, 0.0, np.pi / 2)
    assert jm.to_vkc("cabinet", "cabinet_cabinet_door_joint", -1.5) == ("cabinet_cabinet_door_joint", 1.5)
    assert jm.joints["virtual_base_yaw"].source == "yaw"
    src = jm.to_source(v.q)
    assert src["cabinet"]["cabinet_cabinet_door_joint"] == pytest.approx(-0.4)
    assert src["robot"] == pytest.approx(HOME)
    assert jm.links["cabinet_cabinet_door_joint__inv_frame"].source is None
    assert jm.links["cabinet_body_link"].owner == "cabinet"
    assert JointMap.from_dict(jm.to_dict()).to_dict() == jm.to_dict()


# ---------------------------------------------------------------------------------------- errors
def test_attach_link_not_in_object_tree():
    m = cabinet()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK)
    v.add_object("cabinet", m.tree)
    with pytest.raises(KinematicsError, match="attach link 'cabinet_knob' is not in the tree of object 'cabinet'"):
        v.attach("cabinet", "cabinet_knob")


def test_attaching_an_attached_object():
    v, _ = cabinet_vkc()
    with pytest.raises(KinematicsError, match="object 'cabinet' is already attached"):
        v.attach("cabinet", "cabinet_handle_link")
    assert v.attached == ["cabinet"]


def test_unknown_object_and_detaching_a_free_object():
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK)
    with pytest.raises(KinematicsError, match="object 'ghost' is not in the VKC"):
        v.attach("ghost", "x")
    v.add_object("cube", cube().tree)
    with pytest.raises(KinematicsError, match="object 'cube' is not attached"):
        v.detach("cube")


def test_name_clash_needs_a_prefix():
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK)
    v.add_object("cube", cube().tree)
    with pytest.raises(KinematicsError, match="link names .*cube_base_link.* already used"):
        v.add_object("cube2", cube().tree)
    tree = v.add_object("cube2", cube().tree, prefix="b_")
    assert all(n.startswith("b_") for n in (*tree.links, *tree.joints))
    assert v.object_tree("cube2") is tree
    v.attach("cube2", "b_cube_cube_link")
    assert v.tip_link == "b_cube_base_link"
    att = v.attachment("cube2")
    assert (att.attach_link, att.parent_link) == ("b_cube_cube_link", v.ee_link)
    assert v.attachment("cube") is None


def test_ee_link_must_exist():
    with pytest.raises(KinematicsError, match="end-effector link 'hand' is not a link of robot"):
        VirtualKinematicChain(husky_ur5e(), ee_link="hand")


def test_unknown_vkc_joint_value():
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK)
    with pytest.raises(KinematicsError, match="'cabinet_cabinet_door_joint' is not a joint of the VKC"):
        v.set_joint_values({"cabinet_cabinet_door_joint": 1.0})


def test_panda_on_the_virtual_base(tmp_path, bullet):
    """The chain is not tied to one robot: PyBullet's Panda (meshes, 7 + 2 finger joints) on the base."""
    import pybullet_data

    p, cid = bullet
    panda = load_urdf(pybullet_data.getDataPath() + "/franka_panda/panda.urdf")
    v = VirtualKinematicChain(panda, ee_link="panda_hand")
    v.add_object("cube", cube().tree, pose=yaw_pose(0.5, 0.0, 0.04, 0.0))
    v.attach("cube", "cube_cube_link")
    v.to_urdf(tmp_path / "panda_vkc.urdf")
    body = p.loadURDF(str(tmp_path / "panda_vkc.urdf"), useFixedBase=True, physicsClientId=cid)
    n = p.getNumJoints(body, physicsClientId=cid)
    movable = [i for i in range(n) if p.getJointInfo(body, i, physicsClientId=cid)[2] != p.JOINT_FIXED]
    # the second finger mimics the first: a joint in PyBullet, not a degree of freedom of the VKC
    assert panda.mimic_joint_names == ["panda_finger_joint2"]
    assert len(movable) == len(panda.movable_joint_names) + 3 + 1 == len(v.joint_names) + 1
    p.removeBody(body, physicsClientId=cid)


def test_geometry_world_poses_unchanged_in_the_vkc():
    """Nothing moves: every visual, collision and inertial element of the object sits at the same world
    pose in the VKC as in the object standing in the world, for random joint values."""
    v, models = cabinet_vkc()
    tree = v.object_tree("cabinet")
    rng = np.random.default_rng(20)
    for row in random_q(v, rng, 50):
        q = dict(zip(v.joint_names, row))
        P = v.fk(q)
        q_obj = {"cabinet_cabinet_door_joint": -q["cabinet_cabinet_door_joint"]}
        own = tree.fk(q_obj, P["cabinet_base_link"])
        for name, link in tree.links.items():
            vk = v.tree.links[name]
            assert (len(vk.visuals), len(vk.collisions)) == (len(link.visuals), len(link.collisions))
            pairs = list(zip(link.visuals, vk.visuals)) + list(zip(link.collisions, vk.collisions))
            for a, b in pairs:
                assert np.abs(own[name] @ a.origin - P[name] @ b.origin).max() < 1e-9
            if link.inertial is not None:
                assert np.abs(own[name] @ link.inertial.origin - P[name] @ vk.inertial.origin).max() < 1e-9


def test_copy_is_independent():
    v, _ = cabinet_vkc()
    w = v.copy()
    w.detach("cabinet")
    assert v.attached == ["cabinet"] and w.attached == []


def test_failed_attach_restores_the_chain():
    """A composed-name clash (another object owns the name the inversion needs) fails cleanly."""
    from vkc_up.kinematics.tree import KinematicTree, frame_link

    m = cabinet()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK)
    v.add_object("cabinet", m.tree)
    v.add_object("odd", KinematicTree([frame_link("cabinet_cabinet_door_joint__inv_frame")], []))
    v.attach("odd", "cabinet_cabinet_door_joint__inv_frame")
    before = (v.joint_names, v.tip_link, set(v.tree.links))
    with pytest.raises(KinematicsError, match="cannot compose the VKC: .*duplicate link name"):
        v.attach("cabinet", m.attach_link)
    assert (v.joint_names, v.tip_link, set(v.tree.links)) == before
    assert v.attached == ["odd"]
    with pytest.raises(KinematicsError):
        v.set_joint_values({"cabinet_cabinet_door_joint": 0.1})
