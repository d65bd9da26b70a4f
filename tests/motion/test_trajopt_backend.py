"""motion='trajopt' as an action-instantiation back-end on the drawer task (real scene, PyBullet DIRECT)."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import MotionError
from vkc_up.motion.actions import ActionRunner, MotionOptions
from vkc_up.motion.session import MotionSession
from vkc_up.motion.trajopt.backend import TrajOptRunner, make_runner
from vkc_up.motion.world import dense_path_contacts


@pytest.fixture
def drawer_session():
    from vkc_up.domains import get_task

    with MotionSession(get_task("drawer")) as s:
        yield s


def test_make_runner_picks_the_backend_by_name(drawer_session):
    assert type(make_runner(drawer_session, "rrt")) is ActionRunner
    assert isinstance(make_runner(drawer_session, "trajopt"), TrajOptRunner)
    with pytest.raises(MotionError, match="unknown motion back-end 'ompl'"):
        make_runner(drawer_session, "ompl")


def test_the_pipeline_gives_both_back_ends_the_next_action(drawer_session):
    """The pipeline passes ``next_action`` (the pick look-ahead) only to runners whose ``execute``
    names it; trajopt's once took ``*args, **kw`` and lost the look-ahead in ``vkc-up demo``."""
    from vkc_up.pipeline import _accepts_next_action

    for motion in ("rrt", "trajopt"):
        assert _accepts_next_action(make_runner(drawer_session, motion)), motion


def test_trajopt_pick_reaches_the_handle_collision_free(drawer_session):
    s = drawer_session
    runner = make_runner(s, "trajopt", MotionOptions(strict=False, phase_budget_s=60.0), seed=0)
    xyz, quat = runner.grasp_target(s.object_spec("drawer0"))
    res = runner.execute("(pick-vkc drawer0 drawer0_closed vkc)")
    assert res.success, res.reason
    assert res.path.shape[0] == runner.trajopt.n_steps
    assert res.base_cost > 0 and res.arm_cost > 0
    # the chain now holds the drawer; the grasp pose was reached at the last waypoint
    assert s.vkc.attached == ["drawer0"]
    from vkc_up.kinematics import EE_LINK
    from vkc_up.motion.actions import rotation_angle

    pos, orn = s.world.link_pose(s.body, EE_LINK)
    assert np.linalg.norm(np.asarray(pos) - xyz) < 2e-3  # 1 mm per axis of the grasp frame
    assert rotation_angle(orn, quat) < 0.02
    # the base went around table0 / stayed out of the tables: the world's own dense check agrees
    assert dense_path_contacts(s.world, s.body, s.robot_joints,
                               res.path[-1:, [res.joint_names.index(n) for n in s.robot_joints]]) == []
