"""Chain inversion (Eq. 1): every link stays where it was for all joint values, the object's current
joint values are honoured (not assumed zero), inverting twice gives the original tree back."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import KinematicsError
from vkc_up.kinematics import invert_chain, se3
from vkc_up.kinematics.models import cabinet, door, drawer, husky_ur5e, stick

N = 1000


def _random_q(tree, rng, n):
    cols = []
    for name in tree.movable_joint_names:
        j = tree.joints[name]
        lo, hi = (j.lower, j.upper) if j.lower is not None else (-np.pi, np.pi)
        cols.append(rng.uniform(lo, hi, n))
    return np.stack(cols, axis=1) if cols else np.zeros((n, 0))


CASES = [
    (lambda: cabinet().tree, "cabinet_handle_link"),
    (lambda: drawer().tree, "drawer_handle_link"),
    (lambda: door().tree, "door_handle_link"),
    (lambda: stick().tree, "stick_stick_link"),
    (lambda: husky_ur5e(), "gripper_tcp_link"),  # a 6-joint chain with side branches
]


@pytest.mark.parametrize("make, attach", CASES)
def test_inverted_tree_keeps_every_link_in_place(make, attach):
    tree = make()
    rng = np.random.default_rng(0)
    base = se3.pose_to_matrix([1.0, -2.0, 0.3], [0.1, -0.2, 0.3, 0.9])
    q0 = dict(zip(tree.movable_joint_names, _random_q(tree, rng, 1)[0]))
    inv = invert_chain(tree, attach, q0, base)
    assert inv.tree.root == attach
    assert inv.original_root == tree.root
    # the current configuration is reproduced by the returned values at the returned root pose
    P0, I0 = tree.fk(q0, base), inv.tree.fk(inv.joint_values, inv.root_pose)
    assert max(np.abs(P0[k] - I0[k]).max() for k in P0) < 1e-9
    # and every configuration q maps to q' = sign * q
    Q = _random_q(tree, rng, N)
    P = tree.fk_batch(Q, tree.movable_joint_names, base=base)
    root = P[attach]
    signs = np.array([inv.sign[n] for n in tree.movable_joint_names])
    I = inv.tree.fk_batch(Q * signs, tree.movable_joint_names, base=root)
    err = max(np.abs(P[k] - I[k]).max() for k in tree.links)
    assert err < 1e-9


def test_path_joints_negate_value_and_limits_keep_axis():
    tree = cabinet().tree
    inv = invert_chain(tree, "cabinet_handle_link")
    j, o = inv.tree.joints["cabinet_cabinet_door_joint"], tree.joints["cabinet_cabinet_door_joint"]
    assert inv.sign["cabinet_cabinet_door_joint"] == -1
    assert (j.lower, j.upper) == (-o.upper, -o.lower) == (0.0, np.pi / 2)
    assert np.allclose(j.axis, o.axis)
    assert j.velocity == o.velocity
    # the door joint's origin is not the identity, so a frame link carries the offset
    assert inv.tree.frame_links == {"cabinet_cabinet_door_joint__inv_frame"}
    assert inv.tree.joints["cabinet_cabinet_door_joint__inv_offset"].child == "cabinet_body_link"
    # the off-path branch (shelves) keeps its joint untouched
    assert inv.tree.joints["cabinet_shelf_joint"].parent == "cabinet_body_link"
    assert np.allclose(inv.tree.joints["cabinet_shelf_joint"].origin, tree.joints["cabinet_shelf_joint"].origin)


def test_current_joint_values_are_honoured():
    """An object inverted while its door is open must not jump to its zero pose."""
    tree = cabinet().tree
    base = se3.planar(0.0, -2.3, -1.57)
    q = {"cabinet_cabinet_door_joint": -1.2}
    inv = invert_chain(tree, "cabinet_handle_link", q, base)
    assert inv.joint_values == {"cabinet_cabinet_door_joint": 1.2}
    before = tree.fk(q, base)
    after = inv.tree.fk(inv.joint_values, inv.root_pose)
    assert max(np.abs(before[k] - after[k]).max() for k in before) < 1e-12
    # the zero-configuration pose (what the authors' code uses) would be wrong by the door's swing
    wrong = tree.fk({}, base)["cabinet_handle_link"]
    assert np.linalg.norm(wrong[:3, 3] - inv.root_pose[:3, 3]) > 0.5


@pytest.mark.parametrize("make, attach", CASES)
def test_inverting_twice_gives_the_original_tree(make, attach):
    tree = make()
    rng = np.random.default_rng(4)
    base = se3.planar(0.5, 0.5, 0.5)
    q = dict(zip(tree.movable_joint_names, _random_q(tree, rng, 1)[0]))
    inv = invert_chain(tree, attach, q, base)
    back = invert_chain(inv.tree, tree.root, inv.joint_values, inv.root_pose)
    assert back.tree.root == tree.root
    assert set(back.tree.links) == set(tree.links)
    assert set(back.tree.joints) == set(tree.joints)
    for name, j in tree.joints.items():
        b = back.tree.joints[name]
        assert (b.parent, b.child, b.type) == (j.parent, j.child, j.type)
        assert np.abs(b.origin - j.origin).max() < 1e-12
        assert (b.lower, b.upper) == (j.lower, j.upper)
    assert np.abs(back.root_pose - base).max() < 1e-12
    assert all(abs(back.joint_values[n] - q[n]) < 1e-15 for n in q)
    Q = _random_q(tree, rng, 200)
    A = tree.fk_batch(Q, tree.movable_joint_names, base=base)
    B = back.tree.fk_batch(Q, tree.movable_joint_names, base=base)
    assert max(np.abs(A[k] - B[k]).max() for k in tree.links) < 1e-12


def test_attach_link_not_in_tree():
    with pytest.raises(KinematicsError, match="attach link 'nope' is not in the tree of 'cabinet'"):
        invert_chain(cabinet().tree, "nope")


def test_inverting_at_the_root_is_a_copy():
    tree = stick().tree
    inv = invert_chain(tree, tree.root)
    assert inv.tree.root == tree.root and inv.path == []
