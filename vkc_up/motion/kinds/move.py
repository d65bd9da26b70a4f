"""``(move b1 b2)`` (conventional encoding): the base alone, arm as it is, to a base pose sampled
for ``b2`` (:func:`~vkc_up.motion.kinds.conventional.sample_base`); the arm plan verified from
the pose reached is handed on to the ``open`` / ``close`` after it."""

from __future__ import annotations

from vkc_up.errors import MotionError
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.conventional import base_key, sample_base
from vkc_up.motion.results import ActionKind, ActionResult, ActionTimes, FailureCause


def drive_base(ctx, label: str, goals, t0, t_ik: float) -> ActionResult:
    """The base alone to one of the whole-body ``goals``' base poses (the arm as it is: the goal
    base must be free with it); sets the end state."""
    s = ctx.session
    base = s.base_joints
    base_goals = [{n: g[n] for n in base} for g in goals]
    res = ctx.plan_to(base, base_goals, t0, ctx.base_bounds(s.vkc.q, base_goals))
    if not res.success:
        return ctx.path_failure(label, ActionKind.MOVE_BASE, res, t0, times=ActionTimes(ik_s=t_ik))
    out = ctx.result(label, ActionKind.MOVE_BASE, base, res.path, t0,
                     **ctx.path_facts(res, ik_s=t_ik))
    s.set_q(dict(zip(base, res.path[-1])))
    return out


class Move(Kind):
    name, arity, form = "move", 2, "(move b1 b2)"

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        if any(s.object_spec(o).kind == "articulated" for o in s.vkc.attached):
            raise MotionError(f"{label}: the robot holds an articulated object; it cannot drive")
        ik = sample_base(ctx, label, args[1], t0)
        if not ik.goals:
            return ctx.fail(label, ActionKind.MOVE_BASE, f"no base pose reaches {args[1]!r}: "
                            f"{ik.reason}", t0, cause=FailureCause.IK_UNREACHABLE,
                            times=ActionTimes(ik_s=ik.time_s), ik=ik.ik, seeding=ik.seeding)
        out = drive_base(ctx, label, ik.goals, t0, ik.time_s)
        if not out.success:
            return out
        # the arm grasp and arm-only opening path verified for the base pose reached
        baseline = ctx.handoff.baseline
        baseline.arm_plan = baseline.base_plans.get(base_key(s.vkc.q, s.base_joints))
        out.state_after = s.state()
        return out


KINDS = (Move,)
