"""The conventional ``(move b1 b2)`` that brings a held tool to the object the next action picks
through it (a special case of ``move``: :meth:`ToolMove.applies`).

The base pose is sampled with the same whole-body IK as every other base pose, for the *tool's*
tip at the object's grasp (the baseline's own sampling targets the place pose for any held object,
which for a tool means putting the tool where the object lies); then the base alone drives there
with the arm as it is, as every ``move`` does.
"""

from __future__ import annotations

from vkc_up.errors import MotionError
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.move import drive_base
from vkc_up.motion.results import ActionKind, ActionResult, ActionTimes, FailureCause


def tool_pick_object(session, args, next_call):
    """The object the next action picks through the held tool from the base pose ``args[1]``
    (None if ``(move b1 b2)`` is not followed by such a pick)."""
    if next_call is None or len(args) != 2:
        return None
    nargs = next_call.args
    if next_call.name != "pick" or len(nargs) != 3 or nargs[2] != args[1]:
        return None
    s = session
    held = list(s.vkc.attached)
    if not held or s.object_spec(held[-1]).kind != "tool":
        return None
    try:
        obj = s.object_spec(nargs[0])
    except MotionError:
        return None
    if obj.name in held or obj.grasp is None or obj.name not in s.world.bodies:
        return None
    return obj


class ToolMove(Kind):
    name, arity, form = "move", 2, "(move b1 b2)"

    def applies(self, session, call, next_call) -> bool:
        """``(move b1 b2)`` followed by a pick, from ``b2``, of an object through the held tool."""
        return tool_pick_object(session, call.args, next_call) is not None

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = tool_pick_object(s, args, next_call)
        tool = s.vkc.attached[-1]
        acm = s.allow_grasp(obj.name)
        try:
            xyz, quat = ctx.grasp_target(obj)
            ik = ctx.ik_search(s.robot_joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                               seed_bounds=ctx.base_seed_bounds(xyz))
        finally:
            s.restore_acm(acm)
        if not ik.goals:
            return ctx.fail(label, ActionKind.MOVE_BASE, f"no base pose lets the held {tool!r} "
                            f"reach {obj.name!r}: {ik.reason}", t0,
                            cause=FailureCause.IK_UNREACHABLE, times=ActionTimes(ik_s=ik.time_s), ik=ik.ik, seeding=ik.seeding)
        out = drive_base(ctx, label, ik.goals, t0, ik.time_s)
        if not out.success:
            return out
        ctx.handoff.baseline.arm_plan = None  # the stored arm plan belongs to the own base samples
        out.state_after = s.state()
        return out


KINDS = (ToolMove,)
