"""The pick look-ahead: grasp configurations of an articulated object's handle from which the next
action's motion of that object (a ``place-vkc`` to a joint value) is feasible.

A grasp decides whether the opening works: from some the arm runs into a joint limit or the base
into the wall half-way. So the pick does not take any IK solution of the grasp pose; it asks
:class:`LookaheadPlanner` for grasps with a closed-chain path to the goal value (object not
attached, :func:`~vkc_up.motion.articulated.follow_handle`). The paths are kept for the place, which
re-verifies them on the attached chain.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.articulated import follow_handle
from vkc_up.motion.budget import MIN_SEARCH, Start
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.lookahead_bases import BaseGuidedGrasps
from vkc_up.motion.registry import parse_action
from vkc_up.motion.rrt import PathResult

#: Most batches of grasps the coarse-guide strategy draws (:meth:`LookaheadPlanner.forward_coarse_guide`).
COARSE_BATCHES = 4

#: A path producer: ``(joints, goals, t0, bounds, cap) -> PathResult`` (``cap``: evaluations).
PathProducer = Callable[..., PathResult]


@dataclass
class LookaheadResult:
    """What the look-ahead found.

    Attributes:
        goals: grasp configurations (robot joints), best first.
        paths: per goal, its closed-chain path as (rows, names): robot joints then the object joint
            in the object's own convention, from the grasp to the goal value.
        reach_hint: the last successful reachability check, ``(start, goals, PathResult)``, for the
            pick's path producer (the same query need not be planned twice); None if none.
    """

    goals: list[dict[str, float]] = field(default_factory=list)
    paths: list[tuple[np.ndarray, list[str]]] = field(default_factory=list)
    reach_hint: tuple[np.ndarray, list[dict[str, float]], PathResult] | None = None


class LookaheadPlanner:
    """Grasps from which the next action's object motion is feasible, by three strategies, each
    giving grasp configurations with a closed-chain path to the goal value:

    1. :meth:`forward_from_bases` (``guide_base``, when the task gives base poses for both states
       and the robot stands free at both): grasps with the base near the current state's base pose,
       drawn in batches; for each, a closed-chain IK solution at the goal value with the base near
       the goal state's base pose (a pair whose goal solution runs into an arm-joint limit is
       skipped), and the continuation from the grasp to the goal with the base guided straight
       towards it, first as a quick screen (``lookahead_screen``), then, if no grasp got through,
       resumed with the full recovery tries from where the three furthest stopped; a grasp that
       gets through must be reachable from the start (``lookahead_reach``). Whether a grasp can
       go on is mostly a matter of its arm posture, and a full try of a stuck grasp costs several
       times a screen, hence the two passes;
    2. :meth:`backward_from_goal`: whole-body grasps at the goal value, followed back to the current
       value (the reversed path is kept; the grasps get one reachability check together, kept
       whether it succeeds or not: its path is only a shortcut for the pick);
    3. :meth:`forward_coarse_guide` (``guide_base``): whole-body grasps at the current value, each
       followed to the goal through coarse IK solutions every 0.25
       (:meth:`~vkc_up.motion.actions.ActionRunner.coarse_guide`).

    Each continuation checks the robot and the object moving together between waypoints.

    The reachability check plans with ``reach``, by default the runner's RRT-Connect
    (:meth:`~vkc_up.motion.actions.ActionRunner.rrt_connect`) whatever the runner's back-end: it is
    a feasibility probe with a cap of ``lookahead_reach`` evaluations, which an optimiser that always
    runs to convergence does not answer as cheaply; the trajopt back-end plans the pick itself.

    Args:
        runner: the :class:`~vkc_up.motion.actions.ActionRunner` (session, options, rng, IK goals).
        obj: the articulated object's spec (not attached yet; its grasp is allowed to touch).
        t0: the pick's :class:`~vkc_up.motion.budget.Start` (the look-ahead's budget counts from it).
        reach: the path producer of the reachability check (see above).
    """

    def __init__(self, runner, obj, t0: Start, reach: PathProducer | None = None) -> None:
        self.runner = runner
        self.obj = obj
        self.t0 = t0
        self.reach = reach or runner.rrt_connect
        self.options = runner.options
        self.session = runner.session
        self.world = self.session.world
        self.body = self.session.body
        self.ob = self.world.body(obj.name)
        self.budget = self.options.budget.evaluations * self.options.lookahead_share
        from vkc_up.kinematics import se3

        self.grasp = se3.pose_to_matrix(obj.grasp.pose.xyz, obj.grasp.pose.quat)
        self.cur = float(self.world.get_q(self.ob, [obj.joint])[obj.joint])
        self.goal = self.cur
        self.saved_robot = self.world.get_q(self.body)
        self.result = LookaheadResult()

    # ------------------------------------------------------------------ entry
    def plan(self, next_action: str) -> LookaheadResult | None:
        """Run the strategies in order until one finds grasps; None if ``next_action`` does not
        move this object to a named state (nothing to look ahead for)."""
        goal = self._goal_value(next_action)
        if goal is None:
            return None
        self.goal = goal
        opt = self.options
        try:
            guided = BaseGuidedGrasps(self)
            b_cur, b_goal = guided.spec_base(self.cur), guided.spec_base(goal)
            if opt.guide_base and b_cur is not None and b_goal is not None and \
                    guided.free_base(b_cur, self.cur) and guided.free_base(b_goal, goal):
                self.forward_from_bases(b_cur, b_goal, guided)
            if not self.result.goals:
                self.backward_from_goal()
            if opt.guide_base and not self.result.goals:
                self.forward_coarse_guide()
        finally:
            self.world.set_q(self.ob, {self.obj.joint: self.cur})
            self.world.set_q(self.body, self.saved_robot)
        return self.result

    def _goal_value(self, next_action: str) -> float | None:
        try:
            name, args = parse_action(next_action)
        except MotionError:
            return None
        if name != "place-vkc" or not args or args[0] != self.obj.name or len(args) < 2:
            return None
        try:
            return self.runner.local_state(next_action, self.obj, args[1]).value
        except MotionError:
            return None

    # ------------------------------------------------------------------ strategies
    def forward_from_bases(self, b_cur, b_goal, guided: BaseGuidedGrasps | None = None) -> None:
        """Strategy 1: grasps near the pre-sampled base ``b_cur``, guided to ``b_goal``
        (:class:`~vkc_up.motion.lookahead_bases.BaseGuidedGrasps`)."""
        (guided or BaseGuidedGrasps(self)).run(b_cur, b_goal)

    def backward_from_goal(self) -> None:
        """Strategy 2: grasps at the goal value, followed back to the current value."""
        self.world.set_q(self.body, self.saved_robot)
        for q_open in self._grasps(self.goal, 0.6):
            res = self.follow(q_open, self.goal, self.cur, ())
            if res is None:
                break
            if res.success:
                rows = res.path[::-1].copy()
                self.keep(dict(zip(self.session.robot_joints, rows[0][:-1])), rows,
                           res.joint_names)
        if self.result.goals:
            self.reachable(self.result.goals)

    def forward_coarse_guide(self) -> None:
        """Strategy 3: grasps here, followed forward through coarse closed-chain IK solutions, in
        batches of ``lookahead_goals`` drawn until one gets through, the budget is spent or
        :data:`COARSE_BATCHES` batches are tried: a batch whose coarse guides all stop at a layer
        without a solution costs little of what the look-ahead may spend, and a pick the look-ahead
        gives no grasp falls back to plain IK goals, from which the opening often fails."""
        s = self.session
        for _ in range(COARSE_BATCHES):
            grasps = self._grasps(self.cur, 0.25) if self.elapsed() <= self.budget else []
            if not grasps:
                return
            for q_closed in grasps:
                if self.elapsed() > self.budget:
                    return
                self.world.set_q(self.body, self.saved_robot)
                pts = self.runner.coarse_guide(q_closed, self.cur, self.goal, self.target_at,
                                               s.robot_joints, budget=int(0.25 * self.budget))
                if pts is None:
                    continue
                res = self.follow(q_closed, self.cur, self.goal, pts)
                if res is not None and res.success and self.reachable([q_closed]):
                    self.keep(q_closed, res.path.copy(), res.joint_names)
                    return

    # ------------------------------------------------------------------ steps
    def elapsed(self) -> int:
        """Evaluations spent since the pick began."""
        return self.t0.spent()

    def keep(self, q: dict[str, float], rows: np.ndarray, names: Sequence[str]) -> None:
        self.result.goals.append(q)
        self.result.paths.append((rows, list(names)))

    def target_at(self, v: float) -> IKTarget:
        """Put the object at value ``v``; the end effector's grasp target there."""
        self.world.set_q(self.ob, {self.obj.joint: v})
        xyz, quat = self.runner.grasp_target(self.obj)
        return IKTarget(self.session.ee_link, xyz, quat)

    def _grasps(self, v: float, share: float) -> list[dict[str, float]]:
        """Whole-body grasps with the object at ``v`` (``share`` of the budget)."""
        tg = self.target_at(v)
        n = self.options.lookahead_goals
        out, _why, _t = self.runner.ik_goals(self.session.robot_joints, tg, self.t0,
                                             seed_bounds=self.runner.base_seed_bounds(tg.position),
                                             budget=int(self.budget * share), quality=False,
                                             n_solutions=n)
        return out[:n]

    def follow(self, q_from: Mapping[str, float], v_from: float, v_to: float, guide,
                screen: bool = False):
        """Closed-chain continuation (object not attached) from ``q_from`` at ``v_from`` to
        ``v_to`` along ``guide``; None when the budget is spent."""
        left = self.budget - self.elapsed()
        if left <= 2 * MIN_SEARCH:
            return None
        s, o = self.session, self.options
        self.world.set_q(self.body, q_from)
        self.world.set_q(self.ob, {self.obj.joint: v_from})
        opt = o.continuation
        if screen:  # a quick first pass: give up early where the grasp's arm gets stuck
            opt = replace(opt, perturbations=min(opt.perturbations, o.lookahead_screen[0]),
                          escapes=min(opt.escapes, o.lookahead_screen[1]))
        opt = replace(opt, max_evaluations=int(left), guide_path=guide,
                      weights={**dict(opt.weights), **{n: o.base_weight for n in s.base_joints}})
        return follow_handle(self.world, self.body, s.robot_joints, self.ob, self.obj.joint, v_to,
                             s.ee_link, self.obj.grasp.link, self.grasp, rng=self.runner.rng,
                             options=opt)

    def reachable(self, qs: Sequence[Mapping[str, float]]) -> bool:
        """The path producer finds a path from the start to one of the grasps ``qs`` within
        ``lookahead_reach`` evaluations. A grasp with the shoulder swung over to its other limit can open a
        door but may have no path from the start at all, and a pick that cannot reach its
        look-ahead grasp falls back to one from which the opening fails."""
        cap = self.options.lookahead_reach
        if cap <= 0:
            return True
        s = self.session
        self.world.set_q(self.ob, {self.obj.joint: self.cur})
        self.world.set_q(self.body, self.saved_robot)
        goals_q = [{n: float(q[n]) for n in s.robot_joints} for q in qs]
        self.result.reach_hint = None
        res = self.reach(s.robot_joints, goals_q, self.t0,
                         self.runner.base_bounds(self.saved_robot, goals_q), cap=cap)
        if res.success:
            start = np.array([self.saved_robot[n] for n in s.robot_joints])
            self.result.reach_hint = (start, goals_q, res)
        return res.success
