"""KinematicTree and URDF I/O: FK against the UR5e DH formula, Jacobians against finite differences,
round trips through yourdfpy, and every malformed-URDF path raising UrdfError naming what is wrong."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import KinematicsError, UrdfError
from vkc_up.kinematics import load_urdf, se3, to_urdf_string, write_urdf
from vkc_up.kinematics.models import husky_ur5e
from vkc_up.kinematics.models.husky_ur5e import ARM_JOINTS, UR5E_DH


def _dh(q):
    T = np.eye(4)
    for (d, a, alpha), qi in zip(UR5E_DH, q):
        T = T @ se3.axis_angle([0, 0, 1], qi) @ se3.translation([a, 0, d]) @ se3.axis_angle([1, 0, 0], alpha)
    return T


def test_ur5e_fk_matches_published_dh():
    tree = husky_ur5e()
    rng = np.random.default_rng(0)
    Q = rng.uniform(-np.pi, np.pi, (200, 6))
    P = tree.fk_batch(Q, ARM_JOINTS)
    for k in range(len(Q)):
        rel = se3.inverse(P["ur_arm_base"][k]) @ P["ur_arm_flange"][k]
        assert np.abs(rel - _dh(Q[k])).max() < 1e-12


def test_fk_batch_equals_fk():
    tree = husky_ur5e()
    rng = np.random.default_rng(1)
    Q = rng.uniform(-3, 3, (5, 6))
    base = se3.planar(1.0, -2.0, 0.7)
    P = tree.fk_batch(Q, ARM_JOINTS, base=base)
    for k in range(5):
        single = tree.fk(dict(zip(ARM_JOINTS, Q[k])), base=base)
        for link, T in single.items():
            assert np.abs(P[link][k] - T).max() < 1e-12


def _fd_jacobian(tree, link, q, names, h=1e-6):
    J = np.zeros((6, len(names)))
    for i, n in enumerate(names):
        qp, qm = dict(q), dict(q)
        qp[n] += h
        qm[n] -= h
        Tp, Tm = tree.link_pose(link, qp), tree.link_pose(link, qm)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, i] = se3.rotation_log(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J


def test_jacobian_matches_finite_differences():
    tree = husky_ur5e()
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = {n: float(v) for n, v in zip(ARM_JOINTS, rng.uniform(-3, 3, 6))}
        for link in ("ur_arm_ee_link", "gripper_tcp_link", "ur_arm_forearm_link"):
            J = tree.jacobian(link, q)
            assert np.abs(J - _fd_jacobian(tree, link, q, tree.movable_joint_names)).max() < 1e-6


def test_jacobian_prismatic_column():
    text = _urdf("""<link name="a"/><link name="b"/>
      <joint name="s" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 2 0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>""")
    tree = load_urdf(text)
    J = tree.jacobian("b", {"s": 0.3})
    assert np.allclose(J[:, 0], [0, 1, 0, 0, 0, 0])  # axis normalised


def test_write_then_load_round_trip(tmp_path):
    tree = husky_ur5e()
    path = write_urdf(tree, tmp_path / "r.urdf")
    back = load_urdf(path)
    assert back.movable_joint_names == tree.movable_joint_names
    assert set(back.links) == set(tree.links)
    rng = np.random.default_rng(3)
    q = dict(zip(ARM_JOINTS, rng.uniform(-3, 3, 6)))
    a, b = tree.fk(q), back.fk(q)
    assert max(np.abs(a[k] - b[k]).max() for k in a) < 1e-12
    for name in tree.joints:
        assert back.joints[name].lower == tree.joints[name].lower
        assert back.joints[name].velocity == tree.joints[name].velocity
    # geometry survives
    assert len(back.links["base_link"].collisions) == 1
    assert back.links["base_link"].collisions[0].geometry.cylinder.radius == 0.5


def test_unknown_joint_value_name_is_an_error():
    with pytest.raises(KinematicsError, match="not_a_joint"):
        husky_ur5e().fk({"not_a_joint": 1.0})


def test_mesh_paths_resolved_relative_to_urdf(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "part.stl").write_text("solid x\nendsolid x\n")
    urdf = tmp_path / "m.urdf"
    urdf.write_text(_urdf("""<link name="a"><visual><geometry><mesh filename="meshes/part.stl"/></geometry></visual>
      <collision><geometry><mesh filename="package://meshes/part.stl" scale="2 2 2"/></geometry></collision></link>"""))
    tree = load_urdf(urdf)
    vis = tree.links["a"].visuals[0].geometry.mesh.filename
    col = tree.links["a"].collisions[0].geometry.mesh.filename
    assert vis == col == str((tmp_path / "meshes" / "part.stl").resolve())
    out = tmp_path / "out" / "copy.urdf"
    write_urdf(tree, out)
    assert "../meshes/part.stl" in out.read_text()
    assert load_urdf(out).links["a"].visuals[0].geometry.mesh.filename == vis


def test_panda_from_pybullet_data_loads_with_meshes():
    import pybullet_data

    tree = load_urdf(pybullet_data.getDataPath() + "/franka_panda/panda.urdf")
    assert len([n for n in tree.movable_joint_names if "finger" not in n]) == 7
    assert tree.root == "panda_link0"


# ---------------------------------------------------------------------------------------- bad input
def _urdf(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="t">{body}</robot>\n'


def _write(tmp_path, text, name="bad.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_not_xml_names_the_file(tmp_path):
    p = _write(tmp_path, "<robot name='x'><link name='a'></robot")
    with pytest.raises(UrdfError, match="bad.urdf.*not valid XML"):
        load_urdf(p)


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(UrdfError, match="nothere.urdf.*does not exist"):
        load_urdf(tmp_path / "nothere.urdf")


def test_root_element_must_be_robot(tmp_path):
    with pytest.raises(UrdfError, match="expected <robot>"):
        load_urdf(_write(tmp_path, "<sdf/>"))


def test_loop_is_rejected(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>""")
    with pytest.raises(UrdfError, match="bad.urdf.*loop"):
        load_urdf(_write(tmp_path, text))


def test_link_with_two_parents_is_a_loop(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/><link name="c"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
      <joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>
      <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>""")
    with pytest.raises(UrdfError, match="link 'b' has two parent joints \\('ab' and 'cb'\\)"):
        load_urdf(_write(tmp_path, text))


def test_two_roots_are_rejected(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/><link name="c"/>
      <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>""")
    with pytest.raises(UrdfError, match="bad.urdf.*2 root links \\('a', 'c'\\)"):
        load_urdf(_write(tmp_path, text))


def test_unsupported_joint_type_names_the_joint(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/>
      <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>""")
    with pytest.raises(UrdfError, match="bad.urdf.*joint 'free' has type 'floating'"):
        load_urdf(_write(tmp_path, text))


def test_joint_naming_a_missing_link(tmp_path):
    text = _urdf("""<link name="a"/>
      <joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint>""")
    with pytest.raises(UrdfError, match="joint 'j' names child link 'ghost'"):
        load_urdf(_write(tmp_path, text))


def test_missing_mesh_file_names_link_and_file(tmp_path):
    text = _urdf("""<link name="a"><collision><geometry><mesh filename="meshes/none.stl"/></geometry></collision></link>""")
    with pytest.raises(UrdfError, match="bad.urdf: link 'a' collision: mesh file 'meshes/none.stl' does not exist"):
        load_urdf(_write(tmp_path, text))


def test_joint_without_child_element(tmp_path):
    text = _urdf("""<link name="a"/><joint name="j" type="fixed"><parent link="a"/></joint>""")
    with pytest.raises(UrdfError, match="joint 'j' has no <child"):
        load_urdf(_write(tmp_path, text))


def test_revolute_without_limit(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/>
      <joint name="r" type="revolute"><parent link="a"/><child link="b"/></joint>""")
    with pytest.raises(UrdfError, match="revolute joint 'r' has no <limit>"):
        load_urdf(_write(tmp_path, text))


def test_bad_number(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/>
      <joint name="j" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 zero 0"/></joint>""")
    with pytest.raises(UrdfError, match="bad.urdf: <origin xyz=...> of joint .j. must be three finite numbers"):
        load_urdf(_write(tmp_path, text))


def test_zero_axis(tmp_path):
    text = _urdf("""<link name="a"/><link name="b"/>
      <joint name="c" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>""")
    with pytest.raises(UrdfError, match="joint 'c' has a zero"):
        load_urdf(_write(tmp_path, text))


def test_string_source_round_trips():
    tree = husky_ur5e()
    back = load_urdf(to_urdf_string(tree))
    assert back.source == "<urdf string>"
    assert back.movable_joint_names == tree.movable_joint_names and set(back.links) == set(tree.links)
    q = dict(zip(ARM_JOINTS, np.random.default_rng(5).uniform(-3, 3, 6)))
    a, b = tree.fk(q), back.fk(q)
    assert max(np.abs(a[k] - b[k]).max() for k in a) < 1e-12


def test_no_links(tmp_path):
    with pytest.raises(UrdfError, match="bad.urdf: the model has no links"):
        load_urdf(_write(tmp_path, _urdf("")))


def test_bad_geometry_size_names_link(tmp_path):
    text = _urdf("""<link name="a"><collision><geometry><box size="1 2"/></geometry></collision></link>""")
    with pytest.raises(UrdfError, match="link 'a' collision: box size \\[1.0, 2.0\\]"):
        load_urdf(_write(tmp_path, text))


def test_mutated_urdfs_give_urdf_errors_or_trees():
    """Random deletions / corruptions of a real model: every outcome is a tree or a VkcError."""
    import warnings

    from lxml import etree

    from vkc_up.errors import VkcError
    from vkc_up.kinematics.models import model_path

    src = model_path("cabinet").read_bytes()
    rng = np.random.default_rng(0)
    outcomes = {"tree": 0, "error": 0}
    for _ in range(300):
        root = etree.fromstring(src)
        elements = list(root.iter())[1:]
        for _ in range(int(rng.integers(1, 4))):
            e = elements[int(rng.integers(len(elements)))]
            op = float(rng.random())
            if op < 0.4 and e.getparent() is not None:
                e.getparent().remove(e)
            elif e.attrib:
                key = list(e.attrib)[int(rng.integers(len(e.attrib)))]
                if op < 0.7:
                    del e.attrib[key]
                else:
                    values = ["", "x", "1 2", "nan", "-1e400", "fixed", "cabinet_body_link"]
                    e.attrib[key] = values[int(rng.integers(len(values)))]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                load_urdf(etree.tostring(root).decode(), check_meshes=False).fk({})
                outcomes["tree"] += 1
            except VkcError:
                outcomes["error"] += 1
    assert outcomes["tree"] > 0 and outcomes["error"] > 0
