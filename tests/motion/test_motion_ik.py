"""Tests of vkc_up.motion.ik: verified DLS IK with restarts, limits, free axes, failure reports."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.motion.ik import IKOptions, IKTarget, link_pose_error, quat_to_matrix, solve_ik
from vkc_up.motion.world import World

EE = "lbr_iiwa_link_7"


@pytest.fixture
def kuka_world(kuka_urdf):
    w = World()
    b = w.add_urdf("robot", kuka_urdf, self_collision=True)
    w.derive_acm(robot="robot")
    yield w, b
    w.close()


def test_reaches_random_reachable_poses_within_tolerance(kuka_world):
    w, b = kuka_world
    names = list(b.joints)
    rng = np.random.default_rng(3)
    for _ in range(8):
        q = rng.uniform(-1.0, 1.0, len(names))
        w.set_q_array(b, names, q)
        if w.in_collision():
            continue
        pos, orn = w.link_pose(b, EE)
        w.set_q_array(b, names, np.zeros(len(names)))
        before = w.get_q(b)
        r = solve_ik(w, b, names, IKTarget(EE, pos, orn), rng=rng)
        assert r.success, r.reason
        assert w.get_q(b) == before  # the world is restored
        w.set_q(b, r.q)
        pe, re = link_pose_error(w, b, EE, pos, orn)
        assert pe <= 1e-3 and re <= 0.01
        for n, v in r.q.items():
            lo, hi = b.limits[n]
            assert lo <= v <= hi
        assert not w.in_collision()


def test_unreachable_pose_fails_with_reason(kuka_world):
    w, b = kuka_world
    r = solve_ik(w, b, list(b.joints), IKTarget(EE, [0.3, 0.0, 5.0], [0, 0, 0, 1]),
                 rng=np.random.default_rng(0), options=IKOptions(restarts=5))
    assert not r.success and r.q is None
    assert "no verified IK" in r.reason and EE in r.reason


def test_free_yaw_accepts_any_yaw_but_keeps_tilt(kuka_world):
    w, b = kuka_world
    # orientation with z axis down, yaw arbitrary
    target = IKTarget(EE, [0.45, 0.1, 0.5], [1, 0, 0, 0], free_axis=[0, 0, 1])
    r = solve_ik(w, b, list(b.joints), target, rng=np.random.default_rng(1))
    assert r.success, r.reason
    w.set_q(b, r.q)
    _, orn = w.link_pose(b, EE)
    z_axis = quat_to_matrix(orn)[:, 2]
    assert z_axis == pytest.approx([0, 0, -1], abs=0.011)


def test_joint_limits_enforced(kuka_world):
    """The pose has two elbow branches (joint 4 at about -0.6 or +0.6 rad); from a start with the
    elbow bent negative the IK takes the negative one, unless the limits allow only the positive."""
    w, b = kuka_world
    names = list(b.joints)
    w.set_q_array(b, names, [0.4, 0.9, 0.3, 0.6, 0.2, 0.8, 0.0])
    pos, orn = w.link_pose(b, EE)
    start = np.array([0, 0, 0, -1.2, 0, 0, 0])
    opts = IKOptions(restarts=30)  # a fixed number of seeds, no wall clock
    w.set_q_array(b, names, start)
    free = solve_ik(w, b, names, IKTarget(EE, pos, orn), rng=np.random.default_rng(2), options=opts)
    assert free.success and free.q["lbr_iiwa_joint_4"] < 0, free.reason
    tight = dict(b.limits)
    b.limits["lbr_iiwa_joint_4"] = (0.3, 1.2)  # only the positive elbow branch
    try:
        w.set_q_array(b, names, start)
        r = solve_ik(w, b, names, IKTarget(EE, pos, orn), rng=np.random.default_rng(2),
                     options=opts)
        assert r.success, r.reason
        assert all(0.3 <= q["lbr_iiwa_joint_4"] <= 1.2 for q in r.candidates)
        w.set_q(b, r.q)
        pe, re = link_pose_error(w, b, EE, pos, orn)
        assert pe <= 1e-3 and re <= 0.01
    finally:
        b.limits.update(tight)


def test_the_failure_names_the_closest_candidates_contact():
    """Every candidate may share one shallow contact (a held tool in open fingers) behind deeper,
    varying ones: the reason names the closest candidate's own deepest pair, the one contact that
    stood between the solve and a solution."""
    from vkc_up.motion.acm import LinkRef
    from vkc_up.motion.ik import CollisionTally
    from vkc_up.motion.world import Contact

    finger, stick = LinkRef("robot", "finger"), LinkRef("stick0", "stick")
    torso, table = LinkRef("robot", "torso"), LinkRef("table0", "top")
    tally = CollisionTally()
    tally.add([Contact(torso, table, -0.2), Contact(finger, stick, -0.025)])
    tally.add([Contact(finger, stick, -0.024)])
    tally.add([Contact(torso, table, -0.1), Contact(finger, stick, -0.025)])
    assert tally.closest == pytest.approx(-0.024) and tally.closest_pair == "robot:finger <-> stick0:stick"
    assert tally.summary().endswith("closest candidate -24.0 mm, robot:finger <-> stick0:stick")
