"""``(place o s b)`` (conventional encoding): the arm alone puts the held ``o`` at the place
pose in stages (lift, transfer, lower, release, retreat: the object detached before the retreat)."""

from __future__ import annotations

from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.registry import held_object, task_place
from vkc_up.motion.kinds.grasp_stages import place_in_stages
from vkc_up.motion.results import ActionKind, ActionResult


class Place(Kind):
    name, arity, form = "place", 3, "(place o s b)"

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = held_object(s, label, args[0])
        place = task_place(s, label, args[1])
        target = IKTarget(s.vkc.tip_link, place.pose.xyz, place.pose.quat,
                          free_axis=(0, 0, 1) if "yaw" in place.free_axes else None)
        # lift, transfer, lower, release, retreat (grasp_stages), the arm alone
        return place_in_stages(ctx, label, ActionKind.ARM_PLACE, obj, args[1], target, t0, s.arm_joints,
                               whole_body=False)


KINDS = (Place,)
