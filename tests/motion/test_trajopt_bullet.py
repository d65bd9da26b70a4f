"""trajopt on PyBullet: Jacobians, the swept collision term, and plans on a small mobile arm."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt.bullet_model import BulletModel
from vkc_up.motion.trajopt.collision import CollisionOptions, CollisionTerm
from vkc_up.motion.trajopt.planner import JointGoal, PoseGoal, TrajOptOptions, plan_trajopt
from vkc_up.motion.world import World, dense_path_contacts

_INERTIA = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'
MOBILE_ARM = f"""<?xml version="1.0"?>
<robot name="mobile_arm">
  <link name="world"/>
  <link name="bx">{_INERTIA}</link>
  <link name="by">{_INERTIA}</link>
  <link name="base">{_INERTIA}
    <collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.3" length="0.3"/></geometry></collision>
  </link>
  <link name="l1"><inertial><origin xyz="0.3 0 0"/><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.3 0 0"/><geometry><box size="0.6 0.08 0.08"/></geometry></collision>
  </link>
  <link name="l2"><inertial><origin xyz="0.2 0.1 0"/><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.3 0 0"/><geometry><box size="0.6 0.08 0.08"/></geometry></collision>
  </link>
  <link name="tip"/>
  <joint name="x" type="prismatic"><parent link="world"/><child link="bx"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1" velocity="1"/></joint>
  <joint name="y" type="prismatic"><parent link="bx"/><child link="by"/><axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="1" velocity="1"/></joint>
  <joint name="yaw" type="revolute"><parent link="by"/><child link="base"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.6 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.6 0 0"/></joint>
</robot>
"""
NAMES = ("x", "y", "yaw", "j1", "j2")
Q0 = np.array([0.0, 0.0, 0.0, 0.3, 0.5])


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "mobile_arm.urdf"
    path.write_text(MOBILE_ARM)
    world = World()
    world.add_urdf("robot", str(path), self_collision=True)
    world.add_box("block", [0.3, 0.3, 0.5], [1.5, 0.0, 0.5])
    world.derive_acm("robot")
    yield world
    world.close()


def _fd(f, q, h=1e-3):
    cols = []
    for k in range(q.size):
        dq = np.zeros(q.size)
        dq[k] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.stack(cols, axis=-1)


def test_link_jacobian_matches_finite_differences(scene):
    m = BulletModel(scene, "robot", NAMES)
    q = np.array([0.1, -0.2, 0.4, 0.3, -0.7])
    J = m.link_jacobian("l2", q)
    num = _fd(lambda qq: m.link_pose("l2", qq)[:3, 3], q)
    assert np.allclose(J[:3], num, atol=5e-4)
    J = m.link_jacobian("tip", q)
    num = _fd(lambda qq: m.link_pose("tip", qq)[:3, 3], q)
    assert np.allclose(J[:3], num, atol=5e-4)
    assert np.allclose(J[3:, 2:], [[0, 0, 0], [0, 0, 0], [1, 1, 1]])


def test_collision_rows_linearise_the_signed_distance(scene):
    m = BulletModel(scene, "robot", NAMES)
    term = CollisionTerm(m, CollisionOptions(active_distance=0.6))
    q = np.array([0.4, 0.1, 0.2, 0.3, 0.5])
    rows = term.state_rows(q, True)
    assert any("block" in lab for _, _, lab in rows)
    rng = np.random.default_rng(1)
    for val, g, lab in rows:
        d = rng.normal(size=5) * 1e-3
        after = {l: v for v, _, l in term.state_rows(q + d, False)}
        assert after[lab] - val == pytest.approx(g @ d, abs=2e-5)


def test_base_routes_around_the_box_and_the_arm_reaches_the_pose(scene):
    target = np.eye(4)
    target[:3, 3] = [3.6, 0.3, 0.6]
    goal = PoseGoal("l2", target, free=(False, False, True, True, True, False))
    r = plan_trajopt(scene, "robot", NAMES, Q0, [goal], base_joints=("x", "y", "yaw"),
                     rng=np.random.default_rng(0))
    assert r.success, r.reason
    X = r.path
    assert X.shape == (30, 5) and np.allclose(X[0], Q0)
    m = BulletModel(scene, "robot", NAMES)
    p = m.link_pose("l2", X[-1])
    assert np.linalg.norm(p[:3, 3][:2] - [3.6, 0.3]) < 3e-3
    # the straight base line crosses the block; the plan goes around it
    beside = X[(X[:, 0] > 1.2) & (X[:, 0] < 1.8)]
    assert len(beside) and np.all(np.abs(beside[:, 1]) > 0.6)
    # independent dense re-check, run again here
    assert dense_path_contacts(scene, scene.body("robot"), NAMES, X) == []
    assert np.abs(np.diff(X, axis=0)).max() <= 0.5 + 2e-3


def test_joint_goal_with_base_fixed(scene):
    r = plan_trajopt(scene, "robot", ("j1", "j2"), [0.3, 0.5], [JointGoal({"j1": -1.0, "j2": 1.5}, tol=0.01)],
                     fixed={"x": -1.0, "y": 0.0, "yaw": 0.0})
    assert r.success, r.reason
    assert abs(r.path[-1, 0] + 1.0) <= 0.011 and abs(r.path[-1, 1] - 1.5) <= 0.011


def test_out_of_reach_goal_is_a_reported_failure(scene):
    target = np.eye(4)
    target[:3, 3] = [0.0, 0.0, 3.0]  # 3 m up: the arm moves in a plane at z = 0.5-0.6
    opts = TrajOptOptions(attempts=2)
    opts.ik.restarts = 5
    r = plan_trajopt(scene, "robot", NAMES, Q0, [PoseGoal("tip", target)], base_joints=("x", "y", "yaw"),
                     options=opts)
    assert not r.success
    assert "goal IK" in r.reason and "out of reach" in r.reason


def test_goal_inside_an_obstacle_is_a_reported_failure(scene):
    target = np.eye(4)
    target[:3, 3] = [1.5, 0.0, 0.6]  # the tip inside the block
    opts = TrajOptOptions(attempts=2)
    opts.ik.restarts = 8
    r = plan_trajopt(scene, "robot", NAMES, Q0, [PoseGoal("tip", target, free=(False,) * 3 + (True,) * 3)],
                     base_joints=("x", "y", "yaw"), options=opts)
    assert not r.success
    assert "collision" in r.reason


def test_start_in_collision_is_reported(scene):
    r = plan_trajopt(scene, "robot", NAMES, [1.5, 0.0, 0.0, 0.3, 0.5], [JointGoal({"j1": 0.0})],
                     base_joints=("x", "y", "yaw"))
    assert not r.success and "start state in collision" in r.reason


def test_bad_planner_input_raises(scene):
    with pytest.raises(MotionError, match="no movable joint"):
        plan_trajopt(scene, "robot", ("x", "nope"), [0, 0], [JointGoal({"x": 1.0})])
    with pytest.raises(MotionError, match="q_start has 2 values"):
        plan_trajopt(scene, "robot", NAMES, [0, 0], [JointGoal({"x": 1.0})])
    with pytest.raises(MotionError, match="w_vel"):
        plan_trajopt(scene, "robot", NAMES, Q0, [JointGoal({"x": 1.0})], w_vel=[1, 1, 1, -1, 1])
    with pytest.raises(MotionError, match="w_acc has length 2"):
        plan_trajopt(scene, "robot", NAMES, Q0, [JointGoal({"x": 1.0})], w_acc=[1, 1])
    with pytest.raises(MotionError, match="n_steps"):
        plan_trajopt(scene, "robot", NAMES, Q0, [JointGoal({"x": 1.0})], options=TrajOptOptions(n_steps=1))
    with pytest.raises(MotionError, match="no link"):
        plan_trajopt(scene, "robot", NAMES, Q0, [PoseGoal("nolink", np.eye(4))])
    with pytest.raises(MotionError, match="no goal"):
        plan_trajopt(scene, "robot", NAMES, Q0, [])


def _arm_folded(x, y):
    return [x, y, 0.0, -1.57, 0.0]  # arm along -y, away from the block (at y = 0)


def test_swept_check_bisects_only_where_a_pair_has_no_room(scene):
    """A segment whose ends are clear of the block but whose middle goes through it is caught by the
    bisection even with the pair's threshold lowered to 1 mm; a segment far from everything is
    not sub-sampled at all."""
    m = BulletModel(scene, "robot", NAMES)
    term = CollisionTerm(m, CollisionOptions())
    X = np.array([_arm_folded(0.6, -4.0), _arm_folded(2.4, -4.0)])
    rows, states = term.swept_pairs(X)
    assert len(states) == 2 and not rows
    X = np.array([_arm_folded(0.6, 0.0), _arm_folded(2.4, 0.0)])
    ends = term.swept_pairs(X)[1][:2]
    assert all(term.state_clearance(q) > 0.1 for q in ends)
    term.set_relax({key: 1e-3 for key in term.pair_keys})
    vals = term.evaluate(X)
    assert vals.size and vals.max() > 0.1  # deep inside the block between the steps


def test_thin_path_keeps_the_paths_own_segments_where_a_shortcut_would_clip(scene):
    from vkc_up.motion.trajopt.planner import thin_path

    m = BulletModel(scene, "robot", NAMES)
    term = CollisionTerm(m, CollisionOptions())
    opts = TrajOptOptions()
    free = np.array([_arm_folded(x, -2.0) for x in np.linspace(0.0, 3.0, 41)])
    thin = thin_path(free, 11, [], term, opts)
    assert len(thin) == 11 and np.array_equal(thin[0], free[0]) and np.array_equal(thin[-1], free[-1])
    # around the block on a half circle: a 2-row shortcut would cross it
    a = np.linspace(np.pi, 0.0, 41)
    arc = np.array([_arm_folded(1.5 + 0.9 * np.cos(t), -0.9 * np.sin(t)) for t in a])
    assert dense_path_contacts(scene, scene.body("robot"), NAMES, arc) == []
    thin = thin_path(arc, 2, [], term, opts)
    assert 2 < len(thin) < len(arc)
    assert dense_path_contacts(scene, scene.body("robot"), NAMES, thin) == []
    assert len(thin_path(arc[:5], 11, [], term, opts)) == 5  # short paths are left alone
