"""``(pick-vkc o s vkc)``: the chain's tip reaches the grasp pose of ``o``,
``world_T_ee = world_T_attach(o) * attach_T_ee`` (the spec's grasp), by whole-body IK on the VKC
(base x, y, theta and arm together, seeds drawn around the object) and the strategy's path to
whichever verified goal it connects first; then ``o`` is attached at the achieved relative pose.
A rigid object or a tool taken by the hand is picked in stages, over its grasp candidates
(:func:`~vkc_up.motion.kinds.grasp_stages.pick_in_stages`: pre-grasp, straight approach).

For an articulated object whose next action moves it, the
:class:`~vkc_up.motion.lookahead.LookaheadPlanner` chooses the grasps (with a share of the budget,
never strictly: out of reach, plain IK goals follow), and the closed-chain path of the grasp
reached is handed on to the place (:class:`~vkc_up.motion.kinds.handoff.ChainPlan`).
"""

from __future__ import annotations

from dataclasses import replace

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
        acm_saved = s.allow_grasp(obj.name)
        try:
            la = None
            t_la = 0.0
            if ctx.options.lookahead and obj.kind == "articulated" and next_call is not None:
                la = LookaheadPlanner(ctx, obj, t0).plan(next_call.label)
                t_la = t0.seconds()
            hint = la.reach_hint if la is not None else None  # the look-ahead's reachability path
            out = None
            if la is not None and la.goals:
                out = self._lookahead_goals(ctx, label, obj, t0, la, hint)
                hint = None
            if out is None:
                out = reach(ctx, label, ActionKind.PICK, obj, t0, s.robot_joints, whole_body=True,
                            hint=hint)
        except BaseException:
            s.restore_acm(acm_saved)
            raise
        out.times = replace(out.times, lookahead_s=t_la)
        out.search = replace(out.search, lookahead_used=bool(la is not None and la.goals))
        return grasped(ctx, obj, out, acm_saved)

    @staticmethod
    def _lookahead_goals(ctx, label: str, obj, t0, la, hint) -> ActionResult | None:
        """Reach one of the look-ahead's grasps and hand its closed-chain path on to the place;
        None if none is reached (the pick then falls back to plain IK goals)."""
        out = reach(ctx, label, ActionKind.PICK, obj, t0, ctx.session.robot_joints, whole_body=True,
                    goals=la.goals, cap=int(0.8 * ctx.left(t0)), strict=False, hint=hint)
        if out.success:
            rows, names = la.paths[out.goal_index]
            ctx.handoff.keep_chain_plan(obj.name, ChainPlan(rows, tuple(names)))
            return out
        ctx.handoff.take_chain_plan(obj.name)
        return None


KINDS = (PickVkc,)
