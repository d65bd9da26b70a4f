"""motion='trajopt' as an action-instantiation back-end on the drawer task (real scene, PyBullet DIRECT)."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import MotionError
from vkc_up.motion.actions import ActionRunner, MotionOptions
from vkc_up.motion.budget import MotionBudget
from vkc_up.motion.session import MotionSession
from vkc_up.motion.trajopt.backend import TrajOptPlanner, make_runner
from vkc_up.motion.world import dense_path_contacts


@pytest.fixture
def drawer_session():
    from vkc_up.scene.generators import get_task

    with MotionSession(get_task("drawer")) as s:
        yield s


def test_make_runner_picks_the_backend_by_name(drawer_session):
    assert type(make_runner(drawer_session, "rrt")) is ActionRunner
    assert isinstance(make_runner(drawer_session, "trajopt").planner, TrajOptPlanner)
    with pytest.raises(MotionError, match="unknown motion back-end 'ompl'"):
        make_runner(drawer_session, "ompl")


@pytest.mark.slow
def test_trajopt_pick_reaches_the_handle_collision_free(drawer_session):
    s = drawer_session
    runner = make_runner(s, "trajopt", MotionOptions(strict=False, budget=MotionBudget(evaluations=360_000)), seed=0)
    xyz, quat = runner.context().grasp_target(s.object_spec("drawer0"))
    res = runner.execute("(pick-vkc drawer0 drawer0_closed vkc)")
    assert res.success, res.reason
    # a staged pick: trajopt's free motion to the pre-grasp (T = n_steps rows), then the straight
    # approach into the grasp; the action's path is the two joined at the pre-grasp
    assert [st.stage for st in res.stages] == ["pre-grasp", "approach"]
    pre, approach = res.stages
    assert pre.path.shape[0] == runner.planner.trajopt.n_steps
    assert pre.joint_names == approach.joint_names == res.joint_names
    assert approach.path.shape[0] >= 2 and approach.lines.approach_waypoints == approach.path.shape[0]
    assert np.allclose(pre.path[-1], approach.path[0])
    assert res.path.shape[0] == pre.path.shape[0] + approach.path.shape[0] - 1
    assert np.array_equal(res.path, np.vstack([pre.path, approach.path[1:]]))
    assert res.base_cost > 0 and res.arm_cost > 0
    # the record says the free motion was optimised, and from what
    assert pre.trajopt.iterations > 0 and pre.trajopt.init in ("ik-goal", "rrt-connect")
    assert pre.to_dict()["details"]["trajopt_init"] == pre.trajopt.init
    assert approach.trajopt.init is None  # a straight Cartesian line, not optimised
    # the chain now holds the drawer; the grasp pose was reached at the last waypoint
    assert s.vkc.attached == ["drawer0"]
    from vkc_up.motion.actions import rotation_angle

    pos, orn = s.world.link_pose(s.body, s.ee_link)
    assert np.linalg.norm(np.asarray(pos) - xyz) < 2e-3  # 1 mm per axis of the grasp frame
    assert rotation_angle(orn, quat) < 0.02
    _recheck_clear_of_table0(res)


def _recheck_clear_of_table0(res):
    """Replay the pick's path in a freshly built drawer scene (nothing attached, the handle allowed
    to touch the gripper): collision-free at 1 cm / 0.01 rad steps, and the robot keeps a positive
    clearance from table0 (the corridor's west side) at every waypoint and in between."""
    import pybullet as pb

    from vkc_up.scene.generators import get_task
    from vkc_up.motion.world import interpolate_path

    with MotionSession(get_task("drawer")) as s2:
        s2.allow_grasp("drawer0")
        assert dense_path_contacts(s2.world, s2.body, res.joint_names, res.path) == []
        table = s2.world.body("table0")
        clearance = []
        for row in interpolate_path(res.path, 0.05):
            s2.world.set_q_array(s2.body, res.joint_names, row)
            pts = pb.getClosestPoints(s2.body.uid, table.uid, 1.0, physicsClientId=s2.world.cid)
            clearance.append(min((p[8] for p in pts), default=1.0))
        assert min(clearance) > 0.0, min(clearance)


@pytest.mark.slow
def test_trajopt_optimises_from_rrt_connects_path_as_its_last_resort(drawer_session):
    from vkc_up.motion.ik import IKTarget

    s = drawer_session
    runner = make_runner(s, "trajopt", MotionOptions(strict=False), seed=0)
    ctx = runner.context()
    t0 = ctx.start()
    xyz, quat = ctx.grasp_target(s.object_spec("drawer0"))
    joints = list(s.robot_joints)
    s.allow_grasp("drawer0")  # the goals hold the handle
    ik = ctx.ik_search(joints, IKTarget(s.vkc.tip_link, xyz, quat), t0, seed_bounds=ctx.base_seed_bounds(xyz))
    assert ik.goals, ik.reason
    q0 = [s.vkc.q[n] for n in joints]
    res = runner.planner.plan_from_sampled_path(ctx, joints, ik.goals, t0)
    assert res.success, res.reason
    assert res.extra["trajopt_init"] == "rrt-connect" and res.extra["trajopt_iterations"] > 0
    assert np.allclose(res.path[0], q0)
    goal = ik.goals[res.goal_index]
    assert np.allclose(res.path[-1], [goal[n] for n in joints], atol=1e-3)
    assert dense_path_contacts(s.world, s.body, joints, res.path) == []


@pytest.mark.slow
def test_trajopts_opening_is_initialised_on_its_share_of_the_budget_left(drawer_session, monkeypatch):
    # an opening reached late in its action (half the budget spent before it) still gets its
    # continuation share of what is left: the share is of the budget left, the guide's own
    # evaluations only taken from it, not the action's whole spending a second time
    import vkc_up.motion.articulated as articulated

    s = drawer_session
    runner = make_runner(s, "trajopt", MotionOptions(strict=False, lookahead=False), seed=0)
    assert runner.execute("(pick-vkc drawer0 drawer0_closed vkc)").success
    seen, left = [], []
    real_follow, real_operate = articulated.follow_object_joint, TrajOptPlanner.operate

    def follow(*args, **kw):
        seen.append(kw["options"].max_evaluations)
        return real_follow(*args, **kw)

    def operate_late(self, ctx, label, kind, obj, value, t0, joints):
        s.world.meter.tick(ctx.options.budget.evaluations // 2)
        left.append(ctx.left(t0))
        return real_operate(self, ctx, label, kind, obj, value, t0, joints)

    monkeypatch.setattr(articulated, "follow_object_joint", follow)
    monkeypatch.setattr(TrajOptPlanner, "operate", operate_late)
    runner.execute("(place-vkc drawer0 drawer0_opened vkc)")
    assert seen and left, "the opening was not initialised by the continuation"
    share = runner.planner.init_share * left[0]
    assert 0.6 * share < seen[0] <= share
