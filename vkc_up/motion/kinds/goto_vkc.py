"""``(goto-vkc r q1 q2)``: the whole body to the task's named configuration ``q2`` (a joint-space
goal for the robot joints, which the strategy plans to)."""

from __future__ import annotations

from vkc_up.errors import MotionError
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.results import ActionKind, ActionResult


class GotoVkc(Kind):
    name, arity, form = "goto-vkc", 3, "(goto-vkc r q1 q2)"

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        cfg = s.task.robot.configs.get(args[2])
        if cfg is None:
            raise MotionError(f"{label}: no robot configuration {args[2]!r} in task {s.task.name!r} "
                              f"(have {', '.join(s.task.robot.configs) or 'none'})")
        if any(s.object_spec(o).kind == "articulated" for o in s.vkc.attached):
            raise MotionError(f"{label}: the chain holds an articulated object; use place-vkc")
        goal = dict(zip(s.base_joints, (cfg.base.x, cfg.base.y, cfg.base.yaw)))
        goal.update({n: s.vkc.q[n] for n in s.arm_joints})
        goal.update(cfg.arm)
        joints = s.robot_joints
        res = ctx.plan_to(joints, [goal], t0, ctx.base_bounds(s.vkc.q, [goal]))
        if not res.success:
            return ctx.path_failure(label, ActionKind.GOTO, res, t0)
        out = ctx.result(label, ActionKind.GOTO, joints, res.path, t0, **ctx.path_facts(res))
        s.set_q(dict(zip(joints, res.path[-1])))
        out.state_after = s.state()
        return out


KINDS = (GotoVkc,)
