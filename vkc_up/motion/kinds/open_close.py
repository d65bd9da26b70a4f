"""``(open o s1 s2 b)`` / ``(close o s1 s2 b)`` (conventional encoding): the arm, base where
``move`` left it, grasps the handle in stages (a free motion to a pre-grasp, a straight approach),
moves the object alone (arm-only closed-chain motion, base fixed) to the joint value of ``s2``,
lets the handle go and retreats straight back
(:func:`~vkc_up.motion.kinds.grasp_stages.pick_stages`,
:func:`~vkc_up.motion.kinds.grasp_stages.operate_stages`), all one action of four stages.

The base sampling of the ``move`` before verified an arm grasp and its arm-only operate path from
the pose reached (:class:`~vkc_up.motion.kinds.handoff.ArmPlan`): the approach goes to that grasp
(other IK goals of the handle when it has no clear pre-grasp), and the operate starts from that path.
"""

from __future__ import annotations


from vkc_up.errors import MotionError
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.grasp_stages import operate_stages, pick_stages
from vkc_up.motion.kinds.handoff import ChainPlan
from vkc_up.motion.kinds.stages import run_stages
from vkc_up.motion.results import ActionKind, ActionResult


def _staged(ctx, label: str, obj, value: float, t0, goals) -> ActionResult:
    s = ctx.session
    acm_before = s.world.acm.copy()
    stages = pick_stages(ctx, label, ActionKind.ARM_REACH, obj, t0, s.arm_joints, whole_body=False,
                         acm_before=acm_before, goals=goals)
    stages += operate_stages(ctx, label, ActionKind.ARM_OPERATE, obj, value, t0, s.arm_joints)
    out = run_stages(ctx, label, ActionKind.ARM_OPERATE, stages, t0)
    if not out.success:
        s.restore_acm(acm_before)
    return out


class Open(Kind):
    name, arity, form = "open", 4, "(open|close o s1 s2 b)"

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = s.object_spec(args[0], label)
        if obj.kind != "articulated":
            raise MotionError(f"{label}: {obj.name!r} is not articulated")
        if s.vkc.attached:
            raise MotionError(f"{label}: the robot already holds {s.vkc.attached[-1]!r}")
        ctx.local_state(label, obj, args[1])
        st2 = ctx.local_state(label, obj, args[2])
        plan = ctx.handoff.baseline.take_arm_plan()
        if plan is not None:
            if plan.paths:
                _v, rows, names = plan.paths[0]
                ctx.handoff.keep_chain_plan(obj.name, ChainPlan(rows, tuple(names)))
            out = _staged(ctx, label, obj, st2.value, t0, [{n: plan.grasp[n] for n in s.arm_joints}])
            if out.success:
                return out
            ctx.handoff.take_chain_plan(obj.name)
        return _staged(ctx, label, obj, st2.value, t0, None)


class Close(Open):
    name = "close"


KINDS = (Open, Close)
