"""Look-ahead strategy 1: grasps near the task's pre-sampled base pose, guided to the goal's.

When the task gives base poses for both states of an articulated object and the robot stands free
at both, :class:`BaseGuidedGrasps` draws grasps with the base near the current state's pose; for
each, a closed-chain IK solution at the goal value with the base near the goal state's pose (a pair
whose goal solution runs into an arm-joint limit is skipped), and the continuation from the grasp to
the goal with the base guided straight towards it, first as a quick screen (``lookahead_screen``),
then, if no grasp got through, resumed with the full recovery tries from where the three furthest
stopped. Whether a grasp can go on is mostly a matter of its arm posture, and a full try of a stuck
grasp costs several times a screen, hence the two passes.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Mapping

import numpy as np

from vkc_up.motion.ik import IKTarget, solve_ik

if TYPE_CHECKING:
    from vkc_up.motion.lookahead import LookaheadPlanner


class BaseGuidedGrasps:
    """Strategy 1 of a :class:`~vkc_up.motion.lookahead.LookaheadPlanner` ``planner`` (its session,
    object, budget and steps)."""

    def __init__(self, planner: "LookaheadPlanner") -> None:
        self.p = planner

    def run(self, b_cur, b_goal) -> None:
        """Grasps near the pre-sampled base ``b_cur``, guided to ``b_goal``, into the planner's result."""
        partial: list = []
        first = True
        while not self.p.result.goals and self.p.elapsed() < 0.6 * self.p.budget:
            batch = self._near_base(self.p.target_at(self.p.cur), b_cur, 0.08,
                                    self.p.saved_robot if first else {}, n=6)
            first = False
            if not batch:
                break
            self._screen(batch, b_goal, partial)
        self._resume(partial)

    def _screen(self, batch, b_goal, partial: list) -> None:
        """Follow each grasp of ``batch`` with few recovery tries; keep the first that gets through
        (and is reachable), collect the others that moved for :meth:`_resume`."""
        joints = self.p.session.base_joints
        for q_closed in batch:
            if self.p.elapsed() > 0.6 * self.p.budget:
                return
            self.p.world.set_q(self.p.body, self.p.saved_robot)
            q_goal = self._near_base(self.p.target_at(self.p.goal), b_goal, 0.03, q_closed)
            if not q_goal or self._limit_blocked(q_closed, q_goal[0]):
                continue
            guide = [(self.p.goal, {n: float(q_goal[0][n]) for n in joints})]
            res = self.p.follow(q_closed, self.p.cur, self.p.goal, guide, screen=True)
            if res is None:
                return
            if res.success:
                if self.p.reachable([q_closed]):
                    self.p.keep(q_closed, res.path.copy(), res.joint_names)
                    return
                continue
            if len(res.path) >= 2:
                partial.append((abs(res.reached - self.p.cur), q_closed, res, guide))

    def _resume(self, partial: list) -> None:
        """Resume the three screened grasps that got furthest, with the full recovery tries."""
        for _prog, q_closed, res, guide in sorted(partial, key=lambda p: -p[0])[:3]:
            if self.p.result.goals or self.p.elapsed() > 0.75 * self.p.budget:
                break
            if not self.p.reachable([q_closed]):
                continue
            end = res.path[-1]
            q_end = dict(zip(self.p.session.robot_joints, map(float, end[:-1])))
            rest = self.p.follow(q_end, float(end[-1]), self.p.goal, guide)
            if rest is not None and rest.success:
                self.p.keep(q_closed, np.vstack([res.path, rest.path[1:]]), res.joint_names)

    def _limit_blocked(self, q_from: Mapping[str, float], q_to: Mapping[str, float]) -> bool:
        """An arm joint ends within 0.2 rad of a limit it was not near at ``q_from``: the posture
        would have to pass the limit on the way, and the continuation stops there. Such pairs are
        skipped."""
        lim = self.p.body.limits
        for n in self.p.session.arm_joints:
            lo, hi = lim[n]
            m_to = min(q_to[n] - lo, hi - q_to[n])
            if m_to < 0.2 and m_to < min(q_from[n] - lo, hi - q_from[n]) - 0.1:
                return True
        return False

    def spec_base(self, v: float):
        """The task's pre-sampled base pose of the object's state at value ``v`` (None if none)."""
        for st in self.p.obj.states:
            if st.base is not None and abs(st.value - v) < 1e-9:
                return st.base
        return None

    def free_base(self, b, v: float) -> bool:
        """The robot at base pose ``b`` (arm as now) is collision-free with the object at ``v``."""
        s, w = self.p.session, self.p.world
        try:
            w.set_q(self.p.ob, {self.p.obj.joint: v})
            w.set_q(self.p.body, dict(zip(s.base_joints, (b.x, b.y, b.yaw))))
            return not w.in_collision()
        finally:
            w.set_q(self.p.body, self.p.saved_robot)

    def _near_base(self, tg: IKTarget, b, share: float, arm_from, n: int = 1):
        """Grasps with the base within 0.15 m / 0.2 rad of the spec's base pose ``b``, the first
        seeded with the arm of ``arm_from`` (the current arm where it has none)."""
        s = self.p.session
        bj = s.base_joints
        seed = {**arm_from, **dict(zip(bj, (b.x, b.y, b.yaw)))}
        bounds = {bj[0]: (b.x - 0.15, b.x + 0.15), bj[1]: (b.y - 0.15, b.y + 0.15),
                  bj[2]: (b.yaw - 0.2, b.yaw + 0.2)}
        ik_opt = replace(self.p.options.ik, max_evaluations=int(self.p.budget * share))
        r = solve_ik(self.p.world, self.p.body, s.robot_joints, tg, rng=self.p.runner.rng, seed=seed,
                     seed_bounds=bounds, options=ik_opt, weights={n: 20.0 for n in bj},
                     accept=lambda q: all(lo - 0.05 <= q[n] <= hi + 0.05
                                          for n, (lo, hi) in bounds.items()), n_solutions=n)
        return r.candidates
