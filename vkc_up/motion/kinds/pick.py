"""``(pick o s b)`` (conventional encoding): the arm alone, base where ``move`` left it, reaches
the grasp of the rigid ``o`` in stages (a free motion to a pre-grasp, a straight approach); then
``o`` is attached."""

from __future__ import annotations

from vkc_up.errors import MotionError
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.grasp_stages import pick_in_stages
from vkc_up.motion.results import ActionKind, ActionResult


class Pick(Kind):
    name, arity, form = "pick", 3, "(pick o s b)"
    replans_when_next_fails = True

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = s.object_spec(args[0], label)
        if obj.kind == "articulated":
            raise MotionError(f"{label}: {obj.name!r} is articulated; the conventional domain "
                              "opens and closes it")
        if obj.name in s.vkc.attached:
            raise MotionError(f"{label}: object {obj.name!r} is already held")
        # pre-grasp, straight approach (grasp_stages), over the grasp candidates
        return pick_in_stages(ctx, label, ActionKind.ARM_PICK, obj, t0, s.arm_joints, whole_body=False)


KINDS = (Pick,)
