"""``(place-vkc o s vkc)``: the held object to its place (then detached).

* A **rigid** object: its root (the chain's tip) must reach the place pose ``s`` (with the free
  axis the place allows, e.g. yaw on a table): whole-body IK on the extended chain, then the
  strategy's path there; held by the hand, in stages
  (:func:`~vkc_up.motion.kinds.grasp_stages.place_in_stages`: lift, transfer, lower, release,
  retreat).
* An **articulated** object: the goal is the object joint value of ``s`` (``f_task(q_T) = q_obj``,
  Eq. 4 with k = 1) and the closed chain must stay closed at every waypoint (Eq. 3): the
  strategy's ``operate``, then the release and a straight retreat
  (:func:`~vkc_up.motion.kinds.grasp_stages.operate_stages`). A motion that stopped short of the goal but within the plan's joint-goal
  tolerance settles (:meth:`PlaceVkc.settle`): it is planned to the value reached.
"""

from __future__ import annotations

from vkc_up.errors import MotionError
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.base import Kind, Settled
from vkc_up.motion.kinds.grasp_stages import operate_stages, place_in_stages
from vkc_up.motion.kinds.stages import run_stages
from vkc_up.motion.registry import held_object, task_place
from vkc_up.motion.results import ActionKind, ActionResult, ActionTimes, FailureCause

FREE_AXIS = {"yaw": (0.0, 0.0, 1.0), "roll": (1.0, 0.0, 0.0), "pitch": (0.0, 1.0, 0.0)}


class PlaceVkc(Kind):
    name, arity, form = "place-vkc", 3, "(place-vkc o s vkc)"

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = held_object(s, label, args[0])
        if s.vkc.attached[-1] != obj.name:
            raise MotionError(f"{label}: object {obj.name!r} is held under "
                              f"{s.vkc.attached[-1]!r}; place that first")
        if obj.kind == "articulated":  # operate, release, retreat
            st = ctx.local_state(label, obj, args[1])
            return run_stages(ctx, label, ActionKind.PLACE_ARTICULATED,
                              operate_stages(ctx, label, ActionKind.PLACE_ARTICULATED, obj, st.value, t0,
                                             s.robot_joints), t0)
        out = place_rigid(ctx, label, obj, args[1], t0)
        if out.stages:  # placed in stages: released before its retreat
            return out
        if out.success:
            s.detach(obj.name)
            out.state_after = s.state()
        return out

    def settle(self, ctx, call, failed: ActionResult, tol: float) -> Settled | None:
        """An articulated place whose closed-chain motion stopped short of the goal value, but
        within ``tol`` of it: planned to the value it reached instead; None when the attempt does
        not settle (not such a place, too far off, or the shorter motion fails too)."""
        s = ctx.session
        reached = failed.reached
        args, label = call.args, call.label
        if reached is None or len(args) != 3 or not s.vkc.attached:
            return None
        obj = s.object_spec(args[0])
        if obj.kind != "articulated" or s.vkc.attached[-1] != obj.name:
            return None
        goal = ctx.local_state(label, obj, args[1]).value
        jname, goal_vkc = s.vkc_value(obj.name, obj.joint, goal)
        if abs(float(reached) - goal_vkc) > tol or abs(float(reached) - goal_vkc) < 1e-9:
            return None
        e = s.joint_map.joints[jname]
        value = (float(reached) - e.offset) / e.sign  # back to the object's own convention
        t0 = ctx.start()
        out = run_stages(ctx, label, ActionKind.PLACE_ARTICULATED,
                         operate_stages(ctx, label, ActionKind.PLACE_ARTICULATED, obj, value, t0,
                                        s.robot_joints), t0)
        if not out.success:
            return None
        return Settled(out, f"stopped {abs(value - goal):.4f} short of {args[1]} "
                            f"({obj.joint} = {goal:g}); accepted within the joint-goal "
                            f"tolerance {tol:g}")


def place_rigid(ctx, label: str, obj, place_name: str, t0) -> ActionResult:
    """Whole-body IK of the held rigid ``obj`` at the place pose, then a path there."""
    s = ctx.session
    place = task_place(s, label, place_name)
    axes = [a for a in place.free_axes if a in FREE_AXIS]
    if len(axes) > 1:
        raise MotionError(f"{label}: place {place_name!r} frees {axes}; only one free rotation "
                          "axis is supported")
    target = IKTarget(s.vkc.tip_link, place.pose.xyz, place.pose.quat,
                      free_axis=FREE_AXIS[axes[0]] if axes else None)
    joints = s.robot_joints
    if s.vkc.attached == [obj.name]:  # held by the hand: lift, transfer, lower, release, retreat
        return place_in_stages(ctx, label, ActionKind.PLACE_RIGID, obj, place_name, target, t0, joints, whole_body=True,
                               seed_bounds=ctx.base_seed_bounds(place.pose.xyz))
    ik = ctx.ik_search(joints, target, t0, seed_bounds=ctx.base_seed_bounds(place.pose.xyz))
    if not ik.goals:
        return ctx.fail(label, ActionKind.PLACE_RIGID, f"no IK to put {obj.name!r} at "
                        f"{place_name!r}: {ik.reason}", t0, cause=FailureCause.IK_UNREACHABLE,
                        times=ActionTimes(ik_s=ik.time_s), ik=ik.ik, seeding=ik.seeding)
    res = ctx.plan_to(joints, ik.goals, t0, ctx.base_bounds(s.vkc.q, ik.goals), target=ik.query)
    if not res.success:
        return ctx.path_failure(label, ActionKind.PLACE_RIGID, res, t0, times=ActionTimes(ik_s=ik.time_s))
    out = ctx.result(label, ActionKind.PLACE_RIGID, joints, res.path, t0,
                     **ctx.path_facts(res, ik_s=ik.time_s))
    s.set_q(dict(zip(joints, res.path[-1])))
    return out


KINDS = (PlaceVkc,)
