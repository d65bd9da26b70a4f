"""``(open o s1 s2 b)`` / ``(close o s1 s2 b)`` (conventional encoding): the arm reaches the
handle from the base ``move`` reached, then moves the object alone (arm-only closed-chain motion,
base fixed) to the joint value of ``s2``; then the handle is released.

The base sampling of the ``move`` before verified an arm grasp and its arm-only operate path from
the pose reached (:class:`~vkc_up.motion.kinds.handoff.ArmPlan`): the reach goes to that grasp,
and the operate starts from that path. The result is the operate phase's path (it runs on the
chain holding the object, ``chain_at_start``); the reach phase is in ``phases``.
"""

from __future__ import annotations

from dataclasses import replace

from vkc_up.errors import MotionError
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.handoff import ChainPlan
from vkc_up.motion.kinds.reach import grasped, reach
from vkc_up.motion.results import ActionKind, ActionResult

#: what the execution world records of the untimed reach phase
REACH_NOTE = ("the conventional action returns its operate phase only: the reach to the handle "
              "before it was planned and checked but is not timed or replayed")


def reach_handle(ctx, label: str, obj, t0) -> ActionResult:
    """Arm-only reach of an articulated object's handle from the current base; attaches it."""
    s = ctx.session
    acm_saved = s.allow_grasp(obj.name)
    goals = None
    plan = ctx.handoff.baseline.take_arm_plan()
    if plan is not None:
        goals = [{n: plan.grasp[n] for n in s.arm_joints}]
        if plan.paths:
            _v, rows, names = plan.paths[0]
            ctx.handoff.keep_chain_plan(obj.name, ChainPlan(rows, tuple(names)))
    out = reach(ctx, label, ActionKind.ARM_REACH, obj, t0, s.arm_joints, whole_body=False,
                goals=goals)
    return grasped(ctx, obj, out, acm_saved)


def operate_arm(ctx, label: str, obj, value: float, t0) -> ActionResult:
    """Arm-only closed-chain motion (base fixed) to the object joint ``value``; detaches."""
    s = ctx.session
    out = ctx.operate(label, ActionKind.ARM_OPERATE, obj, value, t0, s.arm_joints)
    if out.success:
        s.detach(obj.name)
        out.state_after = s.state()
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
        q_before = s.vkc.q
        acm_before = s.world.acm.copy()
        reached = reach_handle(ctx, label, obj, t0)
        if not reached.success:
            return reached
        chain = tuple(s.vkc.attached)
        t1 = ctx.start()
        try:
            op = operate_arm(ctx, label, obj, st2.value, t1)
        except MotionError:
            s.undo_pick(obj.name, q_before, acm_before)
            raise
        if not op.success:
            s.undo_pick(obj.name, q_before, acm_before)
            return op
        op.phases = (reached, replace(op))  # the operate phase as planned, before the sums below
        op.time_s = t0.seconds()
        op.evaluations = t0.spent()
        op.base_cost += reached.base_cost
        op.arm_cost += reached.arm_cost
        op.chain_at_start = chain
        op.note = REACH_NOTE
        return op


class Close(Open):
    name = "close"


KINDS = (Open, Close)
