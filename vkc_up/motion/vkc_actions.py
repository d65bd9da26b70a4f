"""Handlers of the VKC encoding's actions: ``goto-vkc``, ``pick-vkc``, ``place-vkc``.

* ``goto-vkc(r, q1, q2)``: a joint-space goal (the named whole-body configuration ``q2`` of the task's
  robot configs) for the robot joints; the runner's path producer plans to it.
* ``pick-vkc(o, s, vkc)``: the chain's tip must reach the grasp pose of ``o``:
  ``world_T_ee = world_T_attach(o) * attach_T_ee`` (the spec's grasp). Whole-body IK on the VKC (base
  x, y, theta and arm together, seeds drawn around the object) gives several verified,
  collision-free goals; the path producer plans to whichever it connects first; then ``o`` is
  attached at the achieved relative pose and the chain is rebuilt. For an articulated object whose
  next action moves it, the :class:`~vkc_up.motion.lookahead.LookaheadPlanner` chooses the goals.
* ``place-vkc(o, s, vkc)`` for a **rigid** object: the held object's root (the chain's new tip) must
  reach the place pose ``s`` (with the free axes the place allows, e.g. yaw on a table); IK on the
  extended chain, path, then ``o`` is detached where it is.
* ``place-vkc(o, s, vkc)`` for an **articulated** object: the goal is the object joint value of ``s``
  (``f_task(q_T) = q_obj``, Eq. 4 with k = 1) and the closed chain must stay closed at every waypoint
  (Eq. 3): :meth:`~vkc_up.motion.actions.ActionRunner.operate`.
"""

from __future__ import annotations

from vkc_up.errors import MotionError
from vkc_up.motion.grasp_stages import pick_in_stages, release_and_retreat, staged_place
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.lookahead import LookaheadPlanner
from vkc_up.motion.registry import HandlerRegistry, check_arity, held_object, task_place
from vkc_up.motion.results import ActionResult

FREE_AXIS = {"yaw": (0.0, 0.0, 1.0), "roll": (1.0, 0.0, 0.0), "pitch": (0.0, 1.0, 0.0)}


def register(registry: HandlerRegistry) -> None:
    """Add the VKC actions' handlers to ``registry``."""
    registry.register("goto-vkc", goto)
    registry.register("pick-vkc", pick)
    registry.register("place-vkc", place, settle=settle_place)


def goto(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``(goto-vkc r q1 q2)``: the whole body to the task's named configuration ``q2``."""
    t0 = runner.start()
    check_arity(label, args, 3, "(goto-vkc r q1 q2)")
    s = runner.session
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
    res = runner.plan_to(joints, [goal], t0, runner.base_bounds(s.vkc.q, [goal]))
    if not res.success:
        return runner.fail(label, "goto", res.reason, t0)
    out = runner.result(label, "goto", joints, res.path, t0, rrt_time_s=res.time_s)
    s.set_q(dict(zip(joints, res.path[-1])))
    out.state_after = s.state()
    return out


def _check_pick(label: str, s, obj) -> None:
    if obj.grasp is None or not obj.graspable:
        raise MotionError(f"{label}: object {obj.name!r} is not graspable")
    if obj.name in s.vkc.attached:
        raise MotionError(f"{label}: object {obj.name!r} is already held")
    held = [o for o in s.vkc.attached if s.object_spec(o).kind != "tool"]
    if held:
        raise MotionError(f"{label}: the robot already holds {held[0]!r}")


def pick(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``(pick-vkc o s vkc)``: whole-body reach of the grasp of ``o``; attaches it.

    For an articulated ``o`` whose next action moves it, the look-ahead's grasps are tried first
    (with a share of the budget, never strictly: out of reach, plain IK goals follow)."""
    t0 = runner.start()
    check_arity(label, args, 3, "(pick-vkc o s vkc)")
    s = runner.session
    obj = s.object_spec(args[0], label)
    _check_pick(label, s, obj)
    runner.planned_paths.pop(obj.name, None)
    acm_saved = s.allow_grasp(obj.name)
    try:
        la = None
        t_la = 0.0
        if runner.options.lookahead and obj.kind == "articulated" and next_action:
            la = LookaheadPlanner(runner, obj, t0).plan(next_action)
            t_la = t0.seconds()
            if la is not None:  # its reachability check's path, for the pick's path producer
                runner.reach_hint = la.reach_hint
        out = _pick_lookahead_goals(runner, label, obj, t0, la) if la is not None and la.goals \
            else None
        if out is None and obj.kind != "articulated" and not s.vkc.attached:  # approach, grasp (grasp_stages)
            out = pick_in_stages(runner, label, "pick", obj, t0, s.robot_joints, whole_body=True,
                              acm_before=acm_saved)
        if out is None:
            out = runner.reach(label, "pick", obj, t0, s.robot_joints, whole_body=True)
    except BaseException:
        s.restore_acm(acm_saved)
        raise
    out.details["lookahead_time_s"] = t_la
    out.details["lookahead_used"] = bool(la is not None and la.goals)
    if not out.success:
        s.restore_acm(acm_saved)
        return out
    s.attach(obj.name)
    out.state_after = s.state()
    return out


def _pick_lookahead_goals(runner, label: str, obj, t0, la) -> ActionResult | None:
    """Reach one of the look-ahead's grasps and keep its closed-chain path for the place; None if
    none is reached (the pick then falls back to plain IK goals)."""
    out = runner.reach(label, "pick", obj, t0, runner.session.robot_joints, whole_body=True,
                       goals=la.goals, cap=int(0.8 * runner.left(t0)), strict=False)
    if out.success:  # keep the closed-chain path of the look-ahead goal reached
        runner.planned_paths[obj.name] = la.paths[out.goal_index]
        return out
    runner.planned_paths.pop(obj.name, None)
    return None


def place(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``(place-vkc o s vkc)``: rigid objects to a place pose, articulated ones to a joint value."""
    t0 = runner.start()
    check_arity(label, args, 3, "(place-vkc o s vkc)")
    s = runner.session
    obj = held_object(s, label, args[0])
    if s.vkc.attached[-1] != obj.name:
        raise MotionError(f"{label}: object {obj.name!r} is held under "
                          f"{s.vkc.attached[-1]!r}; place that first")
    if obj.kind == "articulated":
        st = runner.local_state(label, obj, args[1])
        out = runner.operate(label, "place-articulated", obj, st.value, t0, s.robot_joints)
    else:
        out = place_rigid(runner, label, obj, args[1], t0)
        if out.success and out.kind == "place-rigid" and s.vkc.attached == [obj.name]:
            return release_and_retreat(runner, label, obj.name, out, t0, s.robot_joints)  # release, retreat
    if out.success:
        s.detach(obj.name)
        out.state_after = s.state()
    return out


def place_rigid(runner, label: str, obj, place_name: str, t0) -> ActionResult:
    """Whole-body IK of the held rigid ``obj`` at the place pose, then a path there."""
    s = runner.session
    place = task_place(s, label, place_name)
    axes = [a for a in place.free_axes if a in FREE_AXIS]
    if len(axes) > 1:
        raise MotionError(f"{label}: place {place_name!r} frees {axes}; only one free rotation "
                          "axis is supported")
    target = IKTarget(s.vkc.tip_link, place.pose.xyz, place.pose.quat,
                      free_axis=FREE_AXIS[axes[0]] if axes else None)
    joints = s.robot_joints
    if s.vkc.attached == [obj.name]:  # held by the hand: lift, lower (grasp_stages)
        return staged_place(runner, label, "place-rigid", target, t0, joints, whole_body=True,
                            seed_bounds=runner.base_seed_bounds(place.pose.xyz))
    goals, why, t_ik = runner.ik_goals(joints, target, t0,
                                       seed_bounds=runner.base_seed_bounds(place.pose.xyz))
    if not goals:
        return runner.fail(label, "place-rigid", f"no IK to put {obj.name!r} at {place_name!r}: "
                           f"{why}", t0, ik_time_s=t_ik)
    res = runner.plan_to(joints, goals, t0, runner.base_bounds(s.vkc.q, goals))
    if not res.success:
        return runner.fail(label, "place-rigid", res.reason, t0, ik_time_s=t_ik)
    out = runner.result(label, "place-rigid", joints, res.path, t0, ik_time_s=t_ik,
                        rrt_time_s=res.time_s)
    s.set_q(dict(zip(joints, res.path[-1])))
    return out


def settle_place(runner, label: str, args: list[str], failed: ActionResult, tol: float):
    """An articulated place whose closed-chain motion stopped short of the goal value, but within
    ``tol`` of it: planned to the value it reached instead; ``(result, note)``, or None when the
    attempt does not settle (not such a place, too far off, or the shorter motion fails too)."""
    s = runner.session
    reached = failed.reached
    if reached is None or len(args) != 3 or not s.vkc.attached:
        return None
    obj = s.object_spec(args[0])
    if obj.kind != "articulated" or s.vkc.attached[-1] != obj.name:
        return None
    goal = runner.local_state(label, obj, args[1]).value
    jname, goal_vkc = s.vkc_value(obj.name, obj.joint, goal)
    if abs(float(reached) - goal_vkc) > tol or abs(float(reached) - goal_vkc) < 1e-9:
        return None
    e = s.joint_map.joints[jname]
    value = (float(reached) - e.offset) / e.sign  # back to the object's own convention
    out = runner.operate(label, "place-articulated", obj, value, runner.start(), s.robot_joints)
    if not out.success:
        return None
    s.detach(obj.name)
    out.state_after = s.state()
    return out, (f"stopped {abs(value - goal):.4f} short of {args[1]} ({obj.joint} = {goal:g}); "
                 f"accepted within the joint-goal tolerance {tol:g}")
