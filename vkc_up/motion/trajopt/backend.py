"""trajopt as the second path-planner strategy of the action kinds (``motion="trajopt"``).

:class:`TrajOptPlanner` provides the two primitives of a strategy
(:mod:`vkc_up.motion.kinds.strategy`), so every kind (``goto-vkc``, ``pick-vkc``, ``place-vkc``, the
conventional ``move``, ``pick``, ``place``, ``open``, ``close``, ...) gets the same goals, IK, scene
updates and :class:`~vkc_up.motion.results.ActionResult` as with RRT-Connect:

* :meth:`TrajOptPlanner.plan_to` (free-space motions): for a whole-body motion right after IK goals
  were computed for the chain's tip pose over the same joints (reach, place), the optimiser gets that
  **pose** as its goal (Eq. 4; q_T stays free on the goal manifold) and is initialised from each
  verified IK goal in turn; otherwise (``goto-vkc``, the baseline's base move and its arm-only reach,
  whose base pose was chosen for that arm configuration) the goal is the joint configuration itself.
  When no goal's straight initial path converges, the optimiser starts once more from RRT-Connect's
  path to the goals (:meth:`TrajOptPlanner.plan_from_sampled_path`).
* :meth:`TrajOptPlanner.operate` (articulated place / open / close): the object-joint value is the goal
  and the object's base link is held at its pose at every step (Eq. 3); the first attempt starts from
  the pick look-ahead's closed-chain path when there is one (re-verified on the attached chain, as
  for RRT-Connect), else from the motion package's guided closed-chain continuation (a short share
  of the budget; a partial path still initialises well), later attempts from trajopt's own goal
  IK; the result must also pass the
  motion package's own dense closure re-check
  (:func:`vkc_up.motion.articulated.closure_errors`, ≤ 1 cm / 0.01 rad sub-steps) within the
  continuation's grasp tolerances.

Every path returned has passed :func:`~vkc_up.motion.trajopt.planner.verify_trajectory`, including
the world's dense collision re-check; otherwise the action fails with the optimiser's reason.
Use :func:`~vkc_up.motion.backends.make_runner` to pick a back-end by name.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.backends import MOTION_BACKENDS, make_runner  # noqa: F401 - re-exported
from vkc_up.motion.budget import Start
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds import closed_chain
from vkc_up.motion.results import ActionResult, ActionTimes, ChainHold, FailureCause, TrajOptFacts
from vkc_up.motion.rrt import PathResult
from vkc_up.motion.trajopt.planner import JointGoal, LinkHold, PoseGoal, TrajOptOptions, plan_trajopt

__all__ = ["MOTION_BACKENDS", "TrajOptPlanner", "make_runner"]

#: the least an optimisation (about 0.5 s of work) and the continuation that initialises a
#: closed-chain one (about 0.2 s) are given when little of the action's budget is left.
MIN_TRAJOPT = 3_000
MIN_INIT = 1_200


def _free_axes(target: IKTarget) -> tuple[bool, ...] | None:
    """IK's free world rotation axis as a free axis of the target frame (None if it is not one)."""
    free = [False] * 6
    if target.free_axis is None:
        return tuple(free)
    from vkc_up.motion.ik import quat_to_matrix

    R = quat_to_matrix(target.orientation)
    a = np.asarray(target.free_axis, float)
    a = a / np.linalg.norm(a)
    local = R.T @ a
    k = int(np.argmax(np.abs(local)))
    if abs(local[k]) < 1 - 1e-6:
        return None
    free[3 + k] = True
    return tuple(free)


def _start_of(s, joints: list[str]):
    """An optimisation's start over ``joints``: their values now, which of them are the base's,
    and the other joints' values (held fixed)."""
    start = s.world.get_q(s.body, joints)
    base = [n for n in s.base_joints if n in joints]
    fixed = {n: v for n, v in s.world.get_q(s.body).items() if n not in joints}
    return np.array([start[n] for n in joints]), base, fixed


def _snap(s, joints, r, qg) -> None:
    """End the plan ``r`` exactly on the joint goal ``qg`` (the look-ahead's closed-chain path
    starts there), if the last segment stays collision-free that way."""
    snapped = np.array(r.path, float)
    snapped[-1] = qg
    if s.world.check_motion(s.body, joints, snapped[-2], snapped[-1]):
        r.path = snapped
    s.sync_world()


def _found(joints, r, t_start: Start, k: int) -> PathResult:
    """A successful :func:`plan_trajopt` result ``r`` (initialised from goal ``k``) as a path."""
    return PathResult(True, joints, r.path, "", t_start.seconds(), r.time_s,
                      extra={"trajopt_iterations": r.solver.iterations, "trajopt_qp_solves": r.solver.qp_solves,
                             "trajopt_cost": r.cost, "trajopt_init": "ik-goal"}, goal_index=k)


class TrajOptPlanner:
    """Trajectory optimisation as the path planner of the action kinds.

    Args:
        trajopt: :class:`TrajOptOptions` (defaults: the authors' numbers); the action's budget
            bounds each optimisation.
        init_share: share of the action's budget the closed-chain continuation may use to
            initialise :meth:`operate`.
        chain_step: largest object-joint change per trajopt step of a closed-chain motion (m or rad).
    """

    name = "trajopt"

    def __init__(self, trajopt: TrajOptOptions | None = None, init_share: float = 0.3,
                 chain_step: float = 0.02) -> None:
        self.trajopt = trajopt or TrajOptOptions()
        self.init_share = init_share
        self.chain_step = chain_step

    def _options(self, ctx, t0: Start, cap: int | None = None) -> TrajOptOptions:
        left = max(MIN_TRAJOPT, ctx.left(t0))
        if cap is not None:
            left = min(left, max(MIN_TRAJOPT, cap))
        own = self.trajopt.max_evaluations
        return replace(self.trajopt, max_evaluations=int(left if own is None else min(own, left)))

    def _chain_options(self, ctx, t0: Start, travel: float) -> TrajOptOptions:
        """Options for a closed-chain motion over ``travel`` (object joint units): at least
        ``ceil(travel / chain_step)`` steps. Robot joints move linearly between steps while the
        object turns, so the chain opens between steps by roughly the square of the step; the
        authors' T = 30 spreads a 1.5 rad door over 0.05 rad steps and the dense closure check
        finds the chain 2 cm open between them."""
        o = self._options(ctx, t0)
        return replace(o, n_steps=max(o.n_steps, int(math.ceil(travel / self.chain_step)) + 1))

    @staticmethod
    def _pose_goal(ctx, joints: list[str], goals: Sequence[Mapping[str, float]],
                   target) -> PoseGoal | None:
        """The IK search ``target`` (:class:`~vkc_up.motion.kinds.ik_goals.IKQuery`) as a pose
        goal, if it was for these joints and ``goals`` meet it."""
        if target is None or target.joints != tuple(joints) or not goals:
            return None
        tg = target.target
        s = ctx.session
        if tg.link != s.vkc.tip_link or tg.link not in s.body.link_index:
            return None  # a target for another chain (the look-ahead plans on the attached chain)
        free = _free_axes(tg)
        if free is None:
            return None
        saved = s.world.get_q(s.body)
        try:
            s.world.set_q(s.body, {n: goals[0][n] for n in joints})
            pos, orn = s.world.link_pose(s.body, tg.link)
        finally:
            s.world.set_q(s.body, saved)
        from vkc_up.motion.actions import rotation_angle

        if np.linalg.norm(np.asarray(pos) - np.asarray(tg.position)) > 0.01 or \
                (not any(free[3:]) and rotation_angle(orn, tg.orientation) > 0.05):
            return None  # the goals were made for another target (e.g. a look-ahead grasp)
        return PoseGoal(tg.link, (tg.position, tg.orientation), free)

    def plan_to(self, ctx, joints: list[str], goals: Sequence[Mapping[str, float]], t0: Start,
                bounds: Mapping[str, tuple[float, float]] | None = None,
                cap: int | None = None, *, target=None, hint=None) -> PathResult:
        """Optimise a trajectory from the current state to the pose ``target`` or to one of
        ``goals`` (the look-ahead's ``hint`` is RRT-Connect's path: not used here)."""
        s = ctx.session
        joints = list(joints)
        q1, base, fixed = _start_of(s, joints)
        # whole-body motions get the pose goal (Eq. 4, q_T free on the goal manifold); base-fixed
        # (arm-only, non-VKC baseline) motions go to the verified IK configuration, as RRT-Connect
        # does: the conventional encoding checked its base pose against that arm configuration
        pose_goal = self._pose_goal(ctx, joints, goals, target) if base else None
        t_start = Start.now(s.world.meter)
        reason = "no goal"
        cause = FailureCause.PATH_NOT_FOUND
        try:
            for k, g in enumerate(goals):
                cap_left = None if cap is None else cap - t_start.spent()
                opts = self._options(ctx, t0, cap_left)
                if k and (ctx.left(t0) < 0 or (cap_left is not None and cap_left <= 0)):
                    reason = (f"budget of {ctx.options.budget.evaluations} evaluations spent; "
                              f"last: {reason}")
                    cause = FailureCause.BUDGET_EXHAUSTED
                    break
                qg = np.array([g[n] for n in joints])
                goal = pose_goal or JointGoal(dict(zip(joints, qg)), tol=1e-3)
                opts = replace(opts, attempts=1)
                r = plan_trajopt(s.world, s.body, joints, q1, [goal], base_joints=base or None, fixed=fixed,
                                 q_goal=qg, options=opts, rng=ctx.rng)
                if r.success and pose_goal is None:
                    _snap(s, joints, r, qg)
                if r.success:
                    return _found(joints, r, t_start, k)
                reason = f"trajopt from IK goal {k}: {r.reason}"
            if cause is not FailureCause.BUDGET_EXHAUSTED and goals:
                cap_left = None if cap is None else cap - t_start.spent()
                found = self.plan_from_sampled_path(ctx, joints, goals, t0, bounds, cap_left, pose_goal=pose_goal)
                if found.success:
                    return replace(found, time_s=t_start.seconds())
                reason = f"{reason}; {found.reason}" if found.reason else reason
        finally:
            s.sync_world()
        return PathResult(False, joints, None, reason, t_start.seconds(), cause=cause)

    def plan_from_sampled_path(self, ctx, joints: list[str], goals: Sequence[Mapping[str, float]], t0: Start,
                               bounds: Mapping[str, tuple[float, float]] | None = None, cap: int | None = None,
                               *, pose_goal: PoseGoal | None = None) -> PathResult:
        """The last resort of :meth:`plan_to` when no straight initialisation converged (an arm
        swung through an open cabinet door on the way to its handle): RRT-Connect's path to
        ``goals``, optimised from there (to ``pose_goal`` if given, else to the goal it reached), as
        a sampling planner's output is post-processed by an optimiser (MoveIt's OMPL-then-CHOMP
        pipeline). The result's ``extra["trajopt_init"]`` is ``"rrt-connect"``; a failure with an
        empty reason had no budget left to try."""
        s = ctx.session
        joints = list(joints)
        t_start = Start.now(s.world.meter)
        if ctx.left(t0) <= MIN_TRAJOPT or (cap is not None and cap <= MIN_TRAJOPT):
            return PathResult(False, joints, None, "", 0.0, cause=FailureCause.BUDGET_EXHAUSTED)
        q1, base, fixed = _start_of(s, joints)
        seeded = ctx.rrt_connect(joints, goals, t0, bounds, None if cap is None else cap // 2)
        s.sync_world()
        if not seeded.success:
            return PathResult(False, joints, None, f"RRT-Connect to seed trajopt: {seeded.reason}",
                              t_start.seconds(), cause=seeded.cause)
        k = seeded.goal_index
        qg = np.array([goals[k][n] for n in joints])
        goal = pose_goal or JointGoal(dict(zip(joints, qg)), tol=1e-3)
        opts = replace(self._options(ctx, t0, None if cap is None else cap - t_start.spent()), attempts=1)
        r = plan_trajopt(s.world, s.body, joints, q1, [goal], base_joints=base or None, fixed=fixed,
                         q_goal=qg, options=opts, rng=ctx.rng, X_init=np.asarray(seeded.path, float))
        s.sync_world()
        if r.success and pose_goal is None:
            _snap(s, joints, r, qg)
        if not r.success:
            return PathResult(False, joints, None, f"trajopt from RRT-Connect's path: {r.reason}",
                              t_start.seconds(), cause=FailureCause.PATH_NOT_FOUND)
        out = _found(joints, r, t_start, k)
        out.extra["trajopt_init"] = "rrt-connect"
        return out

    def _initial_chain_path(self, ctx, obj, jname: str, goal: float, joints: list[str],
                            names: list[str], tip: str, tip_pose, t0: Start):
        """The first attempt's start: the closed-chain plan handed on by the pick (re-verified on
        the attached chain), else the guided closed-chain continuation on a share of the budget (a
        partial path still initialises well); ``(rows over names or None, how it was made)``."""
        from vkc_up.motion.articulated import follow_object_joint

        s = ctx.session
        guide = closed_chain.plan_guide(ctx, obj, jname, joints)
        planned = closed_chain.planned_operate(ctx, obj, goal, jname, joints)
        if planned is not None:  # the look-ahead's verified closed-chain path
            rows, pnames = planned[0], planned[1]
            return np.asarray(rows)[:, [pnames.index(n) for n in names]], "lookahead"
        budget = max(MIN_INIT, int(self.init_share * ctx.left(t0)))
        t_init = Start.now(s.world.meter)
        c_opt = replace(ctx.options.continuation, guide_path=guide or closed_chain.operate_guide(
            ctx, jname, goal, joints, int(0.3 * budget)))
        c_opt = replace(c_opt, max_evaluations=max(MIN_INIT, budget - t_init.spent()))
        try:
            cont = follow_object_joint(s.world, s.body, list(joints), jname, goal, tip,
                                       rng=ctx.rng, options=c_opt, tip_pose=tip_pose)
            if cont.path is not None and len(cont.path) >= 2:
                order = [cont.joint_names.index(n) for n in names]
                return np.asarray(cont.path)[:, order], "continuation"
        except MotionError:
            pass
        return None, "continuation"

    def operate(self, ctx, label: str, kind: str, obj, value: float, t0: Start,
                joints: list[str]) -> ActionResult:
        """Closed-chain trajectory optimisation of the held articulated ``obj`` to joint ``value``."""
        from vkc_up.motion.articulated import closure_errors

        s = ctx.session
        jname, goal = s.vkc_value(obj.name, obj.joint, value)
        names = list(joints) + [jname]
        cur = s.world.get_q(s.body)
        q1 = np.array([cur[n] for n in names])
        fixed = {n: v for n, v in cur.items() if n not in names}
        tip = s.vkc.tip_link
        tip_pose = s.world.link_pose(s.body, tip)
        base = [n for n in s.base_joints if n in names]
        copt = ctx.options.continuation
        try:
            X_init, init_by = self._initial_chain_path(ctx, obj, jname, goal, joints, names, tip,
                                                       tip_pose, t0)
            s.sync_world()
            # a longer start path is thinned to about T of its own waypoints (each on the
            # closed-chain manifold, so the chain holds at every step from the start) by
            # plan_trajopt, keeping each shortcut as feasible as the path's own segments
            t_opts = self._chain_options(ctx, t0, abs(goal - q1[-1]))
            r = plan_trajopt(s.world, s.body, names, q1, [JointGoal({jname: goal}, tol=1e-2)],
                             [LinkHold(tip, (tip_pose[0], tip_pose[1]))], base_joints=base or None,
                             fixed=fixed, options=t_opts, rng=ctx.rng, X_init=X_init)
            if r.success:
                pe, re = closure_errors(s.world, s.body, names, r.path, tip, tip_pose)
                if pe > copt.grasp_pos_tol or re > copt.grasp_rot_tol:
                    r.success = False
                    r.reason = (f"closed chain broken in the dense closure re-check "
                                f"({pe * 1000:.1f} mm, {re:.3f} rad)")
        finally:
            s.sync_world()
        if not r.success:
            out = ctx.fail(label, kind, f"trajopt: {r.reason}", t0,
                           cause=FailureCause.CONSTRAINT_VIOLATED)
            out.reached = float(r.path[-1, -1]) if r.path is not None and len(r.path) else None
            return out
        out = ctx.result(label, kind, names, r.path, t0, times=ActionTimes(trajopt_s=r.time_s),
                         trajopt=TrajOptFacts(r.solver.iterations, r.cost, init_by))
        out.max_grasp_error = (float(pe), float(re))
        out.hold = ChainHold.at(tip, tip_pose)
        s.set_q(dict(zip(names, r.path[-1])))
        return out
