"""Placing an object held *through a tool*: a planar push (reference section 3.1, tool-pushed objects).

When the arena's robot holds the stick and "picks" the cube through it, the cube hangs at the end
of the chain world -> base -> arm -> gripper -> stick -> cube, but physically the stick only drags
it: the cube must stay on the floor. The authors' TrajOpt place holds the object's base link with a
planar constraint at every step (position weight (0, 0, 10), rotation weight (10, 10, 0)): **z, roll
and pitch are held, x, y and yaw are free**.

:func:`push_to_place` does this with the sampling-based layer: the object's planar path is the
straight line from where it is to the place's (x, y) (yaw kept when the place frees it, else
interpolated to the place's yaw), cut into steps of ``step`` m; at every step the chain's tip (the
object's base link) is solved by verified whole-body IK seeded at the previous configuration (the
base is cheap, so it drives along), seeds are perturbed locally if that fails, and a step is
accepted only if

* the configuration is collision-free and the straight joint-space motion from the previous one is
  (the world's continuous check, :meth:`~vkc_up.motion.world.World.check_motion`),
* no joint jumps more than ``max_joint_step``,
* the planar constraint holds at the waypoint *and* at ``between`` interpolated states (z within
  ``z_tol``, roll / pitch within ``tilt_tol``).

The conventional encoding's ``place`` of a pushed object runs the same with the arm alone (the base
stays where ``move`` left it).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.ik import IKOptions, IKTarget, quat_to_matrix, solve_ik
from vkc_up.motion.results import ActionResult


@dataclass
class PushOptions:
    """Options of :func:`push_to_place`.

    Attributes:
        step: distance of the object between two waypoints (m).
        yaw_step: largest yaw change of the object between two waypoints (rad).
        z_tol: largest deviation of the object's height from its start height (m).
        tilt_tol: largest roll / pitch deviation from the start orientation (rad).
        max_joint_step: largest change of any joint between two waypoints (rad or m).
        seeds: local seeds tried per step after the previous configuration fails.
        seed_radius: half-width of the local seed box around the previous configuration.
        base_weight: IK motion cost of the base joints (arm joints cost 1): < 1 lets the base drive.
        between: interpolated states per segment checked against the planar constraint.
        height_tol: largest difference between the place's height and the object's (a tool can only
            push along the floor), m.
    """

    step: float = 0.04
    yaw_step: float = 0.1
    z_tol: float = 0.005
    tilt_tol: float = 0.02
    max_joint_step: float = 0.3
    seeds: int = 6
    seed_radius: float = 0.1
    base_weight: float = 0.3
    between: int = 3
    height_tol: float = 0.03


def held_through_tool(session, name: str) -> str | None:
    """The tool ``name`` is held through (the chain's tip is ``name``, the link before it a tool)."""
    held = list(session.vkc.attached)
    if len(held) < 2 or held[-1] != name:
        return None
    spec = session.object_spec(held[-2])
    return spec.name if spec.kind == "tool" else None


def _yaw(r: np.ndarray) -> float:
    return math.atan2(r[1, 0], r[0, 0])


def _rotz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _quat(r: np.ndarray) -> tuple[float, float, float, float]:
    from vkc_up.kinematics import se3

    T = np.eye(4)
    T[:3, :3] = r
    return tuple(map(float, se3.matrix_to_pose(T)[1]))


def push_to_place(runner, label: str, obj, place, joints: Sequence[str], t0: float, *,
                  kind: str = "place-pushed", options: PushOptions | None = None) -> ActionResult:
    """Push the held ``obj`` (through a tool) along the floor to ``place``; sets the end state.

    Args:
        runner: the :class:`~vkc_up.motion.actions.ActionRunner` (session, rng, budget, results).
        label: the action string (for messages and the result).
        obj: the object's spec; it must be the chain's tip, held through a tool.
        place: the target :class:`~vkc_up.scene.spec.Place`.
        joints: the robot joints that move (whole body for the VKC, the arm for the baseline).
        t0: start time of the action (the runner's phase budget counts from it).
        kind: the result's kind.
        options: :class:`PushOptions`.

    Returns:
        An :class:`~vkc_up.motion.results.ActionResult` (the object is *not* detached here).
    """
    opt = options or PushOptions()
    s = runner.session
    w, body = s.world, s.body
    tip = s.vkc.tip_link
    budget = runner.options.phase_budget_s
    p0, q0 = w.link_pose(body, tip)
    p0 = np.asarray(p0, float)
    r0 = quat_to_matrix(q0)
    goal = np.asarray(place.pose.xyz, float)
    if abs(goal[2] - p0[2]) > opt.height_tol:
        return runner.fail(label, kind, f"{obj.name!r} is pushed through a tool along the floor at "
                           f"z = {p0[2]:.3f} m; place {place.name!r} is at z = {goal[2]:.3f} m", t0)
    yaw0 = _yaw(r0)
    if "yaw" in place.free_axes:
        dyaw = 0.0
    else:
        rg = quat_to_matrix(place.pose.quat)
        dyaw = (_yaw(rg) - yaw0 + math.pi) % (2 * math.pi) - math.pi
    dist = float(np.linalg.norm(goal[:2] - p0[:2]))
    n = max(1, int(math.ceil(max(dist / opt.step, abs(dyaw) / opt.yaw_step))))
    names = list(joints)
    weights = {nm: (opt.base_weight if nm in s.base_joints else 1.0) for nm in names}
    lo = np.array([body.limits[nm][0] for nm in names])
    hi = np.array([body.limits[nm][1] for nm in names])
    saved = w.get_q(body)
    cur = np.array([saved[nm] for nm in names])
    rows = [cur.copy()]

    def planar_ok(q: np.ndarray) -> bool:
        w.set_q_array(body, names, q)
        p, qq = w.link_pose(body, tip)
        r = quat_to_matrix(qq)
        tilt = math.acos(max(-1.0, min(1.0, float(r[:, 2] @ r0[:, 2]))))
        return abs(p[2] - p0[2]) <= opt.z_tol and tilt <= opt.tilt_tol

    reached = 0
    why = ""
    try:
        for i in range(1, n + 1):
            if time.perf_counter() - t0 > budget:
                why = "time budget exhausted"
                break
            f = i / n
            xy = p0[:2] + f * (goal[:2] - p0[:2])
            rot = _rotz(f * dyaw) @ r0
            target = IKTarget(tip, (float(xy[0]), float(xy[1]), float(p0[2])), _quat(rot))
            prev = rows[-1]
            seed = dict(zip(names, prev))
            bounds = {nm: (v - opt.seed_radius, v + opt.seed_radius) for nm, v in seed.items()}
            ik = IKOptions(restarts=opt.seeds, max_iters=40, check_collision=True,
                           time_budget_s=max(0.05, budget - (time.perf_counter() - t0)))
            r = solve_ik(w, body, names, target, rng=runner.rng, seed=seed, seed_bounds=bounds,
                         options=ik, weights=weights, n_solutions=min(3, opt.seeds + 1))
            if not r.success:
                why = r.reason
                break
            ok = None
            for cand in r.candidates:
                q = np.clip(np.array([cand[nm] for nm in names]), lo, hi)
                if float(np.max(np.abs(q - prev))) > opt.max_joint_step:
                    why = "a step would jump in joint space"
                    continue
                if not all(planar_ok(prev + k / (opt.between + 1) * (q - prev))
                           for k in range(1, opt.between + 1)):
                    why = "the object would leave the floor plane between waypoints"
                    continue
                if not w.check_motion(body, names, prev, q):
                    why = "the motion between waypoints collides"
                    continue
                ok = q
                break
            if ok is None:
                break
            rows.append(ok)
            reached = i
    finally:
        w.set_q(body, saved)
    if reached < n:
        at = p0[:2] + reached / n * (goal[:2] - p0[:2])
        return runner.fail(label, kind, f"cannot push {obj.name!r} beyond ({at[0]:.2f}, {at[1]:.2f}) "
                           f"toward {place.name!r} ({goal[0]:.2f}, {goal[1]:.2f}) with z, roll and "
                           f"pitch held: {why}", t0, pushed_steps=reached, steps=n)
    path = np.asarray(rows)
    out = runner.result(label, kind, names, path, t0, pushed_steps=n, push_distance_m=dist)
    s.set_q(dict(zip(names, path[-1])))
    return out


def place_pushed(runner, action: str) -> ActionResult | None:
    """Run a place of an object held through a tool as a planar push, or return None if ``action``
    is not such a place (the caller then runs it normally).

    Handles ``(place-vkc o s vkc)`` (whole body) and the conventional ``(place o s b)`` (arm only).
    On success the object is detached where it was pushed to.
    """
    from vkc_up.motion.actions import parse_action

    name, args = parse_action(action)
    if name not in ("place-vkc", "place") or len(args) != 3:
        return None
    s = runner.session
    if args[0] not in s.vkc.attached or held_through_tool(s, args[0]) is None:
        return None
    t0 = time.perf_counter()
    label = f"({name} {' '.join(args)})"
    obj = s.object_spec(args[0], label)
    try:
        place = s.task.place(args[1])
    except Exception:
        raise MotionError(f"{label}: no place {args[1]!r} in task {s.task.name!r}") from None
    joints = s.robot_joints if name == "place-vkc" else s.arm_joints
    kind = "place-pushed" if name == "place-vkc" else "arm-place-pushed"
    out = push_to_place(runner, label, obj, place, joints, t0, kind=kind)
    if out.success:
        s.detach(obj.name)
        out.state_after = s.state()
    runner.history.append(out)
    return out


def move_to_tool_pick(runner, action: str, next_action: str | None) -> ActionResult | None:
    """The conventional ``(move b1 b2)`` that brings a held tool to an object the next action picks
    through it, or None if ``action`` is not such a move (the caller then runs it normally).

    The base pose is sampled with the same whole-body IK as every other base pose, for the *tool's*
    tip at the object's grasp (the baseline's own sampling targets the place pose for any held
    object, which for a tool means putting the tool where the object lies); then the base alone
    drives there with the arm as it is, as every ``move`` does.
    """
    from vkc_up.motion.actions import parse_action

    if not next_action:
        return None
    name, args = parse_action(action)
    nname, nargs = parse_action(next_action)
    if name != "move" or len(args) != 2 or nname != "pick" or len(nargs) != 3 or nargs[2] != args[1]:
        return None
    s = runner.session
    held = list(s.vkc.attached)
    if not held or s.object_spec(held[-1]).kind != "tool":
        return None
    obj = s.object_spec(nargs[0])
    if obj.name in held or obj.grasp is None or obj.name not in s.world.bodies:
        return None
    t0 = time.perf_counter()
    label = f"(move {' '.join(args)})"
    acm = s.allow_grasp(obj.name)
    try:
        xyz, quat = runner.grasp_target(obj)
        goals, why, t_ik = runner.ik_goals(s.robot_joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                                           seed_bounds=runner.base_seed_bounds(xyz))
    finally:
        s.restore_acm(acm)
    if not goals:
        out = runner.fail(label, "move-base", f"no base pose lets the held {held[-1]!r} reach "
                          f"{obj.name!r}: {why}", t0, ik_time_s=t_ik)
        runner.history.append(out)
        return out
    base = s.base_joints
    base_goals = [{n: g[n] for n in base} for g in goals]
    res = runner.plan_to(base, base_goals, t0, runner.base_bounds(s.vkc.q, base_goals))
    if not res.success:
        out = runner.fail(label, "move-base", res.reason, t0, ik_time_s=t_ik)
        runner.history.append(out)
        return out
    out = runner.result(label, "move-base", base, res.path, t0, ik_time_s=t_ik, rrt_time_s=res.time_s)
    s.set_q(dict(zip(base, res.path[-1])))
    if hasattr(runner, "_arm_plan"):
        runner._arm_plan = None  # the baseline's stored arm plan belongs to its own base samples
    out.state_after = s.state()
    runner.history.append(out)
    return out
