"""``(place o s b)`` (conventional encoding): the arm alone puts the held ``o`` at the place
pose; then ``o`` is detached."""

from __future__ import annotations

from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.registry import held_object, task_place
from vkc_up.motion.results import ActionKind, ActionResult, FailureCause


class Place(Kind):
    name, arity, form = "place", 3, "(place o s b)"

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = held_object(s, label, args[0])
        place = task_place(s, label, args[1])
        target = IKTarget(s.vkc.tip_link, place.pose.xyz, place.pose.quat,
                          free_axis=(0, 0, 1) if "yaw" in place.free_axes else None)
        ik = ctx.ik_search(s.arm_joints, target, t0)
        if not ik.goals:
            return ctx.fail(label, ActionKind.ARM_PLACE, f"no arm IK to put {obj.name!r} at "
                            f"{args[1]!r} from this base: {ik.reason}", t0,
                            cause=FailureCause.IK_UNREACHABLE, ik_time_s=ik.time_s, **ik.details)
        res = ctx.plan_to(s.arm_joints, ik.goals, t0)
        if not res.success:
            return ctx.path_failure(label, ActionKind.ARM_PLACE, res, t0, ik_time_s=ik.time_s)
        out = ctx.result(label, ActionKind.ARM_PLACE, s.arm_joints, res.path, t0,
                         ik_time_s=ik.time_s)
        s.set_q(dict(zip(s.arm_joints, res.path[-1])))
        s.detach(obj.name)
        out.state_after = s.state()
        return out


KINDS = (Place,)
