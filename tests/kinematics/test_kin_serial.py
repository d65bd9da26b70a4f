"""The compiled serial chain (vkc_up.kinematics.serial): its pose and Jacobian equal the tree's FK and
Jacobian (1e-12) and yourdfpy's FK, on the exported VKC (prismatic base, revolute arm, attached objects),
with mimic joints following their drivers and joints outside the columns held at their values."""

from __future__ import annotations

import numpy as np
import pytest
from kin_cases import BUILDERS, GRIPPER, random_q

from vkc_up.errors import KinematicsError
from vkc_up.kinematics import load_urdf, se3
from vkc_up.kinematics.serial import ChainStep, SerialChain


@pytest.mark.parametrize("case", list(BUILDERS))
def test_chain_equals_tree_fk_and_jacobian_on_the_vkc(case):
    v, _ = BUILDERS[case]()
    tree, names = v.tree, v.joint_names
    rng = np.random.default_rng(5)
    base = se3.pose_to_matrix([0.4, -1.2, 0.3], [0.0, 0.0, np.sin(0.4), np.cos(0.4)])
    for link in (tree.leaf_links[-1], v.ee_link):
        chain = tree.serial_chain(link, names)
        for row in random_q(v, rng, 50, base_range=5.0):
            q = dict(zip(names, row))
            pose, jac = chain.pose_and_jacobian(row, base)
            assert np.abs(pose - tree.link_pose(link, q, base)).max() < 1e-12
            assert np.abs(jac - tree.jacobian(link, q, names, base)).max() < 1e-12
            assert np.abs(chain.pose(row, base) - pose).max() == 0.0


def test_chain_agrees_with_yourdfpy(tmp_path):
    import yourdfpy

    v, _ = BUILDERS["cabinet"]()
    v.to_urdf(tmp_path / "vkc.urdf")
    u = yourdfpy.URDF.load(str(tmp_path / "vkc.urdf"), build_scene_graph=True, load_meshes=False)
    link = v.tree.leaf_links[-1]
    chain = v.tree.serial_chain(link, v.joint_names)
    for row in random_q(v, np.random.default_rng(6), 20, base_range=5.0):
        u.update_cfg(dict(zip(v.joint_names, row)))
        assert np.abs(chain.pose(row) - u.get_transform(link, "world")).max() < 1e-9


def test_mimic_joints_follow_and_other_joints_are_held():
    tree = load_urdf(GRIPPER)
    rng = np.random.default_rng(7)
    both = tree.serial_chain("tip", ["left_joint", "wrist"])  # columns in any order
    only_wrist = tree.serial_chain("tip", ["wrist"], q={"left_joint": 0.03})
    for w, d in rng.uniform([-3, 0], [3, 0.04], (20, 2)):
        q = {"wrist": w, "left_joint": d}
        pose, jac = both.pose_and_jacobian([d, w])
        assert np.abs(pose - tree.link_pose("tip", q)).max() < 1e-12
        assert np.abs(jac - tree.jacobian("tip", q, ["left_joint", "wrist"])).max() < 1e-12
        held = {"wrist": w, "left_joint": 0.03}
        pose, jac = only_wrist.pose_and_jacobian([w])
        assert np.abs(pose - tree.link_pose("tip", held)).max() < 1e-12
        assert np.abs(jac - tree.jacobian("tip", held, ["wrist"])).max() < 1e-12
    # the mimic joint's motion is in its driver's column: tip_joint = 2 * wrist
    assert np.abs(both.pose_and_jacobian([0.0, 0.3])[1][5, 1]) == pytest.approx(3.0)


def test_bad_steps_are_refused():
    with pytest.raises(KinematicsError, match="unknown joint kind"):
        SerialChain([ChainStep(np.eye(4), "spherical", (0, 0, 1), 0)], 1)
    with pytest.raises(KinematicsError, match="column 2 outside"):
        SerialChain([ChainStep(np.eye(4), "revolute", (0, 0, 1), 2)], 2)
