"""Path-planner strategies: how a kind's motion is found, apart from what the kind asks for.

A strategy provides two primitives on an :class:`~vkc_up.motion.kinds.context.ActionContext`:

* ``plan_to(ctx, joints, goals, t0, bounds, cap, *, target, hint) -> PathResult``: a path from the
  current values of ``joints`` to any of the joint ``goals`` (``target``: the
  :class:`~vkc_up.motion.kinds.ik_goals.IKQuery` those goals were solved for, if any; ``hint``: the look-ahead's reachability path for this very query);
* ``operate(ctx, label, kind, obj, value, t0, joints) -> ActionResult``: the closed-chain motion of
  the held articulated ``obj`` to its joint ``value``, the end state set on success.

:class:`SamplingPlanner` is RRT-Connect with the closed-chain continuation; the trajectory
optimiser is :class:`~vkc_up.motion.trajopt.backend.TrajOptPlanner`. Kinds never ask which one
they run on.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Mapping, Protocol, Sequence, Tuple

import numpy as np

from vkc_up.motion.articulated import follow_object_joint
from vkc_up.motion.budget import MIN_SEARCH, Start
from vkc_up.motion.kinds import closed_chain
from vkc_up.motion.results import ActionResult, ActionTimes, ChainHold, FailureCause, SearchFacts
from vkc_up.motion.rrt import PathResult

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.kinds.context import ActionContext
    from vkc_up.motion.kinds.ik_goals import IKQuery

#: the look-ahead's reachability check ``(start row, goals, PathResult)``
ReachHint = Tuple[np.ndarray, list, PathResult]


class PathPlanner(Protocol):
    """A path-planner strategy (see the module docstring)."""

    name: str

    def plan_to(self, ctx: ActionContext, joints: list[str], goals: Sequence[Mapping[str, float]],
                t0: Start, bounds: Mapping[str, tuple[float, float]] | None = None,
                cap: int | None = None, *, target: IKQuery | None = None,
                hint: ReachHint | None = None) -> PathResult: ...

    def operate(self, ctx: ActionContext, label: str, kind: str, obj, value: float, t0: Start,
                joints: list[str]) -> ActionResult: ...


def hint_matches(ctx: ActionContext, joints: list[str], goals, hint: ReachHint | None) -> bool:
    """``hint`` planned this very query: same joints, start and goals."""
    if hint is None:
        return False
    s = ctx.session
    h_start, h_goals, h_res = hint
    q_now = s.world.get_q(s.body, joints)
    now = np.array([q_now[n] for n in joints])
    return list(joints) == list(h_res.joint_names) and np.array_equal(now, h_start) and \
        [dict(g) for g in goals] == h_goals


class SamplingPlanner:
    """RRT-Connect for free-space motions, the closed-chain continuation for ``operate``."""

    name = "rrt"

    def plan_to(self, ctx: ActionContext, joints: list[str], goals: Sequence[Mapping[str, float]],
                t0: Start, bounds: Mapping[str, tuple[float, float]] | None = None,
                cap: int | None = None, *, target=None, hint: ReachHint | None = None) -> PathResult:
        """RRT-Connect (:meth:`ActionContext.rrt_connect`), or the ``hint``'s path when the
        look-ahead planned this very query already."""
        if hint_matches(ctx, joints, goals, hint):
            return hint[2]
        return ctx.rrt_connect(joints, goals, t0, bounds, cap)

    def operate(self, ctx: ActionContext, label: str, kind: str, obj, value: float, t0: Start,
                joints: list[str]) -> ActionResult:
        """Closed-chain continuation of the held articulated ``obj`` to its joint ``value``.

        The closed-chain plan handed on for ``obj`` is used when it passes the attached-chain
        check, else it guides the continuation (coarse closed-chain IK solutions without one).
        """
        s = ctx.session
        jname, goal = s.vkc_value(obj.name, obj.joint, value)
        first_budget = max(MIN_SEARCH, ctx.left(t0))
        guide = closed_chain.plan_guide(ctx, obj, jname, joints)
        planned = closed_chain.planned_operate(ctx, obj, goal, jname, joints)
        if planned is not None:
            rows, names, err, tip, tip_pose = planned
            out = ctx.result(label, kind, names, rows, t0, search=SearchFacts(planned_by="lookahead"))
            out.max_grasp_error = err
            out.hold = ChainHold.at(tip, tip_pose)
            s.set_q(dict(zip(names, rows[-1])))
            return out
        tip = s.vkc.tip_link
        tip_pose = s.world.link_pose(s.body, tip)
        # the planned path (it failed the attached-chain re-check) or coarse IK solutions
        opt = closed_chain.continuation_options(ctx)
        opt = replace(opt, guide_path=guide or closed_chain.operate_guide(
            ctx, jname, goal, joints, int(0.2 * first_budget)))
        opt = replace(opt, max_evaluations=max(MIN_SEARCH, ctx.left(t0)))
        res = follow_object_joint(s.world, s.body, list(joints), jname, goal, tip, rng=ctx.rng,
                                  options=opt, tip_pose=tip_pose)
        if not res.success:
            out = ctx.fail(label, kind, res.reason, t0, cause=FailureCause.CONSTRAINT_VIOLATED,
                           times=ActionTimes(continuation_s=res.time_s))
            out.reached = float(res.reached)
            return out
        out = ctx.result(label, kind, res.joint_names, res.path, t0,
                         times=ActionTimes(continuation_s=res.time_s),
                         search=SearchFacts(ik_calls=res.ik_calls))
        out.max_grasp_error = res.max_grasp_error
        out.hold = ChainHold.at(tip, tip_pose)
        s.set_q(dict(zip(res.joint_names, res.path[-1])))
        return out
