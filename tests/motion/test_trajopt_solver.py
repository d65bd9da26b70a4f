"""The SQP solver of vkc_up.motion.trajopt on problems whose optimum is known."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt import (
    ConstraintTerm,
    Linearization,
    SQPOptions,
    StepTerm,
    TrajOptProblem,
    solve_sqp,
    straight_line,
)
from vkc_up.motion.trajopt.goals import JointTarget, PoseTarget, so3_log

NAMES = ("a", "b", "c")


def _joint_problem(goal, T=20, tol=1e-3, **kw):
    return TrajOptProblem(NAMES, np.zeros(3), n_steps=T, lower=-5 * np.ones(3), upper=5 * np.ones(3),
                          terms=[StepTerm("goal", JointTarget(NAMES, dict(zip(NAMES, goal)), tol), [-1],
                                          coeff=100.0)], **kw)


def test_free_trajectory_converges_to_the_straight_line():
    goal = [1.0, -2.0, 0.5]
    p = _joint_problem(goal)
    X0 = np.random.default_rng(0).normal(0.0, 0.3, (20, 3))
    r = solve_sqp(p, X0)
    assert r.success, r.reason
    X = r.trajectory
    assert np.allclose(X[0], 0.0)
    assert np.all(np.abs(X[-1] - goal) <= 1e-3 + 1e-6)
    # the optimum of Eq. 2 with fixed ends is the uniformly spaced straight line
    assert np.max(np.abs(X - straight_line(X[0], X[-1], 20))) < 1e-3
    assert r.cost == pytest.approx(p.cost(straight_line(X[0], X[-1], 20)), rel=1e-3)


def test_velocity_bound_makes_a_far_goal_infeasible_and_is_reported():
    p = _joint_problem([4.0, 0.0, 0.0], T=10, max_step=0.2)  # 9 steps x 0.2 < 4
    r = solve_sqp(p, straight_line(np.zeros(3), [4.0, 0, 0], 10))
    assert not r.success
    assert "violated" in r.reason
    assert max(r.violations["goal"], r.violations["velocity"]) > 1e-2


def test_velocity_and_acceleration_bounds_hold():
    p = _joint_problem([3.0, 0.0, 0.0], T=12, max_step=0.4, max_acc=0.1)
    r = solve_sqp(p, np.zeros((12, 3)))
    assert r.success, r.reason
    d1 = np.abs(np.diff(r.trajectory, axis=0))
    d2 = np.abs(np.diff(r.trajectory, n=2, axis=0))
    assert d1.max() <= 0.4 + 1e-3 and d2.max() <= 0.1 + 1e-3


class _Planar2R:
    """Exact planar 2R kinematics (link lengths 1, 1) as a KinematicModel, z = 0."""

    joint_names = ("j1", "j2")

    def link_pose(self, link, q):
        a, b = q
        T = np.eye(4)
        c, s = np.cos(a + b), np.sin(a + b)
        T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        T[:3, 3] = [np.cos(a) + np.cos(a + b), np.sin(a) + np.sin(a + b), 0.0]
        return T

    def link_jacobian(self, link, q):
        a, b = q
        J = np.zeros((6, 2))
        J[0] = [-np.sin(a) - np.sin(a + b), -np.sin(a + b)]
        J[1] = [np.cos(a) + np.cos(a + b), np.cos(a + b)]
        J[5] = [1.0, 1.0]
        return J


def test_pose_goal_met_within_tolerance_with_free_axes():
    kin = _Planar2R()
    target = np.eye(4)
    target[:3, 3] = [0.5, 1.2, 0.0]
    free = (False, False, True, True, True, True)  # position x, y only
    fn = PoseTarget(kin, "tip", target, free, pos_tol=1e-3)
    p = TrajOptProblem(kin.joint_names, [0.3, 0.4], n_steps=15, lower=[-3, -3], upper=[3, 3],
                       terms=[StepTerm("goal", fn, [-1])])
    r = solve_sqp(p, np.tile([0.3, 0.4], (15, 1)))
    assert r.success, r.reason
    tip = kin.link_pose("tip", r.trajectory[-1])[:3, 3]
    assert np.all(np.abs(tip[:2] - [0.5, 1.2]) <= 1e-3 + 1e-4)


def test_pose_error_jacobian_matches_finite_differences():
    kin = _Planar2R()
    target = np.eye(4)
    c, s = np.cos(0.7), np.sin(0.7)
    target[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    target[:3, 3] = [1.0, 0.5, 0.0]
    fn = PoseTarget(kin, "tip", target).err
    q = np.array([0.2, 0.9])
    e, J = fn(q)
    h = 1e-6
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = h
        num = (fn(q + dq)[0] - fn(q - dq)[0]) / (2 * h)
        assert np.allclose(num, J[:, k], atol=1e-6)


class _KeepOut(ConstraintTerm):
    """States of a 2-D point trajectory stay outside a disc: r - |x_t - c| <= 0 (at the steps)."""

    kind = "ineq"

    def __init__(self, c, r):
        self.name, self.coeff, self.c, self.r = "keepout", 10.0, np.asarray(c, float), float(r)

    def linearize(self, X):
        T = X.shape[0]
        d = X - self.c
        n = np.linalg.norm(d, axis=1)
        g = -d / n[:, None]
        J = sp.csr_matrix((g.ravel(), (np.repeat(np.arange(T), 2), np.arange(2 * T))), shape=(T, 2 * T))
        return Linearization(self.r - n, J)


def test_point_obstacle_is_respected_and_the_path_bends_around_it():
    names = ("x", "y")
    goal = StepTerm("goal", JointTarget(names, {"x": 4.0, "y": 0.0}, 1e-3), [-1], coeff=100.0)
    p = TrajOptProblem(names, [0.0, 0.0], n_steps=25, lower=[-10, -10], upper=[10, 10],
                       terms=[goal, _KeepOut([2.0, 0.0], 0.5)], max_step=0.5, max_acc=None)
    X0 = straight_line([0, 0], [4, 0], 25)
    X0[1:-1, 1] += 0.05  # break the symmetry of the straight line through the centre
    r = solve_sqp(p, X0)
    assert r.success, r.reason
    dist = np.linalg.norm(r.trajectory - [2.0, 0.0], axis=1)
    assert dist.min() >= 0.5 - 1e-3
    assert abs(r.trajectory[:, 1]).max() > 0.4  # it went around, not through
    assert np.allclose(r.trajectory[-1], [4.0, 0.0], atol=1.1e-3)


def test_so3_log_roundtrip_near_pi():
    ang = np.pi - 1e-6
    R = np.array([[np.cos(ang), -np.sin(ang), 0], [np.sin(ang), np.cos(ang), 0], [0, 0, 1]])
    assert np.allclose(np.abs(so3_log(R)), [0, 0, ang], atol=1e-5)


@pytest.mark.parametrize("kw, match", [
    ({"n_steps": 1}, "n_steps"),
    ({"w_vel": [-1.0, 1.0, 1.0]}, "w_vel"),
    ({"w_acc": [1.0, 1.0]}, "w_acc has length 2"),
    ({"max_step": 0.0}, "max_step"),
    ({"q_start": [9.0, 0.0, 0.0]}, "outside its limits"),
    ({"lower": [1, 1, 1], "upper": [0, 0, 0], "q_start": [0.5, 0.5, 0.5]}, "above upper"),
])
def test_bad_problem_input_raises_motion_error(kw, match):
    args = dict(joint_names=NAMES, q_start=np.zeros(3), n_steps=10, lower=-5 * np.ones(3), upper=5 * np.ones(3))
    args.update(kw)
    with pytest.raises(MotionError, match=match):
        TrajOptProblem(**args)


def test_bad_initial_trajectory_and_options_raise():
    p = _joint_problem([1, 1, 1], T=10)
    with pytest.raises(MotionError, match="shape"):
        solve_sqp(p, np.zeros((9, 3)))
    with pytest.raises(MotionError, match="non-finite"):
        solve_sqp(p, np.full((10, 3), np.nan))
    with pytest.raises(MotionError, match="trust_shrink"):
        SQPOptions(trust_shrink=1.5)
    with pytest.raises(MotionError, match="not among the planned joints"):
        JointTarget(NAMES, {"zz": 1.0})
    with pytest.raises(MotionError, match="tolerance"):
        JointTarget(NAMES, {"a": 1.0}, tol=-1.0)


def test_an_infeasible_last_iterate_falls_back_to_the_best_feasible_one():
    """With a penalty too weak for the cost (mu tiny, never raised) the iterates cut through the
    obstacle; the solver must return the feasible detour it started from (or a feasible improvement),
    never the infeasible last iterate."""
    names = ("x", "y")
    goal = StepTerm("goal", JointTarget(names, {"x": 4.0, "y": 0.0}, 1e-3), [-1], coeff=100.0)
    keepout = _KeepOut([2.0, 0.0], 0.5)
    p = TrajOptProblem(names, [0.0, 0.0], n_steps=25, lower=[-10, -10], upper=[10, 10],
                       terms=[goal, keepout], max_step=0.5, max_acc=None)
    X0 = straight_line([0, 0], [4, 0], 25)
    X0[1:-1, 1] = 1.0 * np.sin(np.linspace(0, np.pi, 25)[1:-1])  # a detour well clear of the disc
    assert (keepout.linearize(X0).values <= 0).all()
    weak = SQPOptions(initial_merit_coeff=1e-6, max_merit_coeff_increases=0)
    r = solve_sqp(p, X0, weak)
    assert r.best_feasible_iteration is not None, r.reason
    assert r.success and "best feasible iterate" in r.reason
    assert np.linalg.norm(r.trajectory - [2.0, 0.0], axis=1).min() >= 0.5 - 1e-3
    assert np.allclose(r.trajectory[-1], [4.0, 0.0], atol=1.1e-3)
    assert r.cost <= p.cost(X0) + 1e-9
    # a start that is itself infeasible has no such fallback: the failure is reported
    through = straight_line([0, 0], [4, 0], 25)
    through[1:-1, 1] = 0.05  # through the disc, off its centre
    r2 = solve_sqp(p, through, weak)
    assert not r2.success and r2.best_feasible_iteration is None


def test_a_terms_own_tolerance_decides_when_its_rows_count_as_met():
    """A goal the velocity bound keeps 0.02 short: infeasible at cnt_tolerance 1e-3, met when its
    term carries a tolerance of 0.05 (the closed-chain rows use this: IK-made grasps leave ~1 mrad)."""
    def problem(tolerance):
        goal = StepTerm("goal", JointTarget(NAMES, {"a": 1.0, "b": 0.0, "c": 0.0}, 0.0), [-1],
                        kind="ineq", coeff=100.0, tolerance=tolerance)
        return TrajOptProblem(NAMES, np.zeros(3), n_steps=5, lower=-5 * np.ones(3), upper=5 * np.ones(3),
                              terms=[goal], max_step=0.245, max_acc=None)  # 4 x 0.245 = 0.98

    X0 = straight_line(np.zeros(3), [0.98, 0, 0], 5)
    strict = solve_sqp(problem(None), X0)
    assert not strict.success and strict.violations["goal"] == pytest.approx(0.02, abs=2e-3)
    loose = solve_sqp(problem(0.05), X0)
    assert loose.success, loose.reason
    with pytest.raises(MotionError, match="tolerance must be > 0"):
        StepTerm("goal", JointTarget(NAMES, {"a": 1.0}), [-1], tolerance=0.0)


def test_projection_puts_the_rows_of_a_start_path_on_the_chain():
    """Rows off a closed-chain hold by IK-tolerance amounts are moved onto it (the first row and the
    fixed columns are not touched); a row that cannot be projected within the limits is left."""
    from vkc_up.motion.trajopt.goals import PoseError
    from vkc_up.motion.trajopt.planner import project_onto_holds

    kin = _Planar2R()
    target = kin.link_pose("tip", np.array([0.3, 0.9]))
    hold = PoseError(kin, "tip", target, free=(False, False, True, True, True, True))  # tip x, y held
    X = np.array([[0.3, 0.9], [0.302, 0.899], [0.299, 0.903]])
    Y = project_onto_holds(X, [hold], np.array([-3.0, -3.0]), np.array([3.0, 3.0]))
    assert np.array_equal(Y[0], X[0])
    assert all(np.abs(hold(Y[t])[0]).max() <= 1e-4 for t in (1, 2))
    assert np.abs(Y - X).max() < 0.01
    tight = project_onto_holds(X, [hold], np.array([-3.0, -3.0]), np.array([3.0, 0.895]))
    assert np.array_equal(tight[1], X[1])  # the chain closes only with j2 = 0.9, past its limit
    fixed = project_onto_holds(X, [hold], np.array([-3.0, -3.0]), np.array([3.0, 3.0]), fixed_cols=[0])
    assert np.array_equal(fixed[:, 0], X[:, 0])
