"""``(pick-vkc o s vkc)``: the chain's tip reaches the grasp pose of ``o``,
``world_T_ee = world_T_attach(o) * attach_T_ee`` (the spec's grasp), by whole-body IK on the VKC
(base x, y, theta and arm together, seeds drawn around the object) and the strategy's path to
whichever verified goal it connects first; then ``o`` is attached at the achieved relative pose.
A rigid object or a tool taken by the hand is picked in stages, over its grasp candidates
(:func:`~vkc_up.motion.kinds.grasp_stages.pick_in_stages`: pre-grasp, straight approach).

A handle (an articulated object) is picked in the same stages. When the next action moves it, the
:class:`~vkc_up.motion.lookahead.LookaheadPlanner` chooses the grasp configurations the approach
ends at (never strictly: when none has a clear pre-grasp, plain IK goals follow), and the
closed-chain path of the grasp reached is handed on to the place
(:class:`~vkc_up.motion.kinds.handoff.ChainPlan`). A grasp through a held tool is the tool's
tip's: a plain reach, no stages.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.grasp_stages import pick_in_stages
from vkc_up.motion.kinds.handoff import ChainPlan
from vkc_up.motion.kinds.reach import grasped, reach
from vkc_up.motion.lookahead import LookaheadPlanner
from vkc_up.motion.results import ActionKind, ActionResult


def check_pick(label: str, s, obj) -> None:
    """MotionError naming the action unless ``obj`` can be picked now."""
    if obj.grasp is None or not obj.graspable:
        raise MotionError(f"{label}: object {obj.name!r} is not graspable")
    if obj.name in s.vkc.attached:
        raise MotionError(f"{label}: object {obj.name!r} is already held")
    held = [o for o in s.vkc.attached if s.object_spec(o).kind != "tool"]
    if held:
        raise MotionError(f"{label}: the robot already holds {held[0]!r}")


class PickVkc(Kind):
    name, arity, form = "pick-vkc", 3, "(pick-vkc o s vkc)"
    replans_when_next_fails = True

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = s.object_spec(args[0], label)
        check_pick(label, s, obj)
        ctx.handoff.take_chain_plan(obj.name)
        if obj.kind != "articulated" and not s.vkc.attached:  # by the hand: pre-grasp, approach
            out = pick_in_stages(ctx, label, ActionKind.PICK, obj, t0, s.robot_joints, whole_body=True)
            out.state_after = s.state() if out.success else None
            return out
        if obj.kind != "articulated":  # a grasp through a held tool: the tool's tip, no stages
            return self._reach(ctx, label, obj, t0)
        la, t_la = None, 0.0
        if ctx.options.lookahead and next_call is not None:
            acm_saved = s.allow_grasp(obj.name)  # the look-ahead's grasps touch the handle
            try:
                la = LookaheadPlanner(ctx, obj, t0).plan(next_call.label)
            finally:
                s.restore_acm(acm_saved)
            t_la = t0.seconds()
        out = None
        if la is not None and la.goals:  # pre-grasp, approach to one of the look-ahead's grasps
            out = pick_in_stages(ctx, label, ActionKind.PICK, obj, t0, s.robot_joints, whole_body=True,
                                 goals=la.goals)
            if out.success:
                self._hand_on(ctx, obj, la)
            else:
                ctx.handoff.take_chain_plan(obj.name)
        if out is None or not out.success:  # plain IK goals of the handle's grasp
            out = pick_in_stages(ctx, label, ActionKind.PICK, obj, t0, s.robot_joints, whole_body=True)
        out.times = replace(out.times, lookahead_s=t_la)
        out.search = replace(out.search, lookahead_used=bool(la is not None and la.goals))
        out.state_after = s.state() if out.success else None
        return out

    @staticmethod
    def _reach(ctx, label: str, obj, t0) -> ActionResult:
        """The reach of a held tool's tip to ``obj``'s grasp, then ``obj`` attached."""
        s = ctx.session
        acm_saved = s.allow_grasp(obj.name)
        try:
            out = reach(ctx, label, ActionKind.PICK, obj, t0, s.robot_joints, whole_body=True)
        except BaseException:
            s.restore_acm(acm_saved)
            raise
        return grasped(ctx, obj, out, acm_saved)

    @staticmethod
    def _hand_on(ctx, obj, la) -> None:
        """The closed-chain path of the look-ahead grasp the approach ended at, for the place."""
        q = ctx.session.vkc.q
        names = ctx.session.robot_joints
        off = [max(abs(g[n] - q[n]) for n in names) for g in la.goals]
        k = int(np.argmin(off))
        if off[k] < 1e-6:
            rows, names = la.paths[k]
            ctx.handoff.keep_chain_plan(obj.name, ChainPlan(rows, tuple(names)))


KINDS = (PickVkc,)
