"""The reach every pick composes: IK to an object's grasp pose over some joints, then the
strategy's path there."""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.ik_goals import IKGoals
from vkc_up.motion.results import ActionResult, ActionTimes, FailureCause, SearchFacts

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.budget import Start
    from vkc_up.motion.kinds.context import ActionContext
    from vkc_up.motion.kinds.strategy import ReachHint


def reach(ctx: ActionContext, label: str, kind: str, obj, t0: Start, joints: Sequence[str], *,
          whole_body: bool, accept=None, goals=None, cap: int | None = None,
          strict: bool | None = None, hint: ReachHint | None = None) -> ActionResult:
    """IK to the grasp pose of ``obj`` over ``joints``, then a path there; sets the end state.

    ``goals`` (verified grasp configurations, e.g. from the look-ahead) replace the IK, and the
    path goes to one of them exactly (the look-ahead's closed-chain path starts there);
    ``strict`` overrides the options' strictness; ``hint``: the look-ahead's path for this query.
    """
    s = ctx.session
    xyz, quat = ctx.grasp_target(obj)
    target = IKTarget(s.vkc.tip_link, xyz, quat)
    seeds = ctx.base_seed_bounds(xyz) if whole_body else None
    ik = IKGoals(list(goals)) if goals else \
        ctx.ik_search(joints, target, t0, seed_bounds=seeds, accept=accept)
    if not ik.goals:
        return ctx.fail(label, kind, f"no IK for the grasp of {obj.name!r} at "
                        f"({xyz[0]:.2f}, {xyz[1]:.2f}, {xyz[2]:.2f}): {ik.reason}", t0,
                        cause=FailureCause.IK_UNREACHABLE, strict=strict,
                        times=ActionTimes(ik_s=ik.time_s), ik=ik.ik, seeding=ik.seeding)
    bounds = ctx.base_bounds(s.vkc.q, ik.goals) if whole_body else None
    res = ctx.plan_to(joints, ik.goals, t0, bounds, cap=cap, target=ik.query, hint=hint)
    if not res.success:
        return ctx.path_failure(label, kind, res, t0, strict=strict, times=ActionTimes(ik_s=ik.time_s))
    out = ctx.result(label, kind, joints, res.path, t0,
                     search=SearchFacts(ik_goals=len(ik.goals), states_checked=res.states_checked),
                     **ctx.path_facts(res, ik_s=ik.time_s),
                     ik=ik.ik, seeding=ik.seeding)
    out.goal_index = res.goal_index
    s.set_q(dict(zip(joints, res.path[-1])))
    return out


def grasped(ctx: ActionContext, obj, out: ActionResult, acm_saved) -> ActionResult:
    """The end of a pick's reach ``out``: on success ``obj`` is attached and the state recorded; on
    failure the allowed collisions saved before the grasp was allowed (``acm_saved``) come back."""
    s = ctx.session
    if not out.success:
        s.restore_acm(acm_saved)
        return out
    s.attach(obj.name)
    out.state_after = s.state()
    return out
