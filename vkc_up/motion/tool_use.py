"""Tool use: placing an object held *through a tool* is a planar push, and the conventional ``move``
before a pick through a held tool drives so that the tool reaches the object.

When the arena's robot holds the stick and "picks" the cube through it, the cube hangs at the end
of the chain world -> base -> arm -> gripper -> stick -> cube, but physically the stick only drags
it: the cube must stay on the floor. So the place holds the object's base link with a planar
constraint at every step, as the authors' optimisation-based place does: **z, roll and pitch are
held, x, y and yaw are free**.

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

:func:`register` puts both cases in front of the general handlers of ``place-vkc``, ``place`` and
``move``, each with the condition that recognises it (:func:`is_pushed_place`,
:func:`is_tool_move`).
"""

from __future__ import annotations

import math

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.budget import MIN_SEARCH
from vkc_up.motion.ik import IKOptions, IKTarget, quat_to_matrix, solve_ik
from vkc_up.motion.registry import HandlerRegistry, parse_action, task_place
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


def push_to_place(runner, label: str, obj, place, joints: Sequence[str], t0, *,
                  kind: str = "place-pushed", options: PushOptions | None = None) -> ActionResult:
    """Push the held ``obj`` (through a tool) along the floor to ``place``; sets the end state.

    Args:
        runner: the :class:`~vkc_up.motion.actions.ActionRunner` (session, rng, budget, results).
        label: the action string (for messages and the result).
        obj: the object's spec; it must be the chain's tip, held through a tool.
        place: the target :class:`~vkc_up.scene.spec.Place`.
        joints: the robot joints that move (whole body for the VKC, the arm for the baseline).
        t0: the action's :class:`~vkc_up.motion.budget.Start` (its budget counts from it).
        kind: the result's kind.
        options: :class:`PushOptions`.

    Returns:
        An :class:`~vkc_up.motion.results.ActionResult` (the object is *not* detached here).
    """
    push = _PlanarPush(runner, obj, place, joints, t0, options or PushOptions())
    if abs(push.goal[2] - push.p0[2]) > push.opt.height_tol:
        return runner.fail(label, kind, f"{obj.name!r} is pushed through a tool along the floor at "
                           f"z = {push.p0[2]:.3f} m; place {place.name!r} is at "
                           f"z = {push.goal[2]:.3f} m", t0)
    reached, why = push.run()
    goal, p0, n = push.goal, push.p0, push.n
    if reached < n:
        at = p0[:2] + reached / n * (goal[:2] - p0[:2])
        return runner.fail(label, kind, f"cannot push {obj.name!r} beyond ({at[0]:.2f}, {at[1]:.2f}) "
                           f"toward {place.name!r} ({goal[0]:.2f}, {goal[1]:.2f}) with z, roll and "
                           f"pitch held: {why}", t0, pushed_steps=reached, steps=n)
    path = np.asarray(push.rows)
    out = runner.result(label, kind, push.names, path, t0, pushed_steps=n,
                        push_distance_m=push.dist)
    runner.session.set_q(dict(zip(push.names, path[-1])))
    return out


class _PlanarPush:
    """The waypoints of one push (see the module docstring): the straight planar line cut into
    ``n`` steps, each solved by local IK from the previous waypoint and checked."""

    def __init__(self, runner, obj, place, joints: Sequence[str], t0,
                 opt: PushOptions) -> None:
        self.runner, self.opt, self.t0 = runner, opt, t0
        s = runner.session
        self.w, self.body = s.world, s.body
        self.tip = s.vkc.tip_link
        self.budget = runner.options.budget.evaluations
        p0, q0 = self.w.link_pose(self.body, self.tip)
        self.p0 = np.asarray(p0, float)
        self.r0 = quat_to_matrix(q0)
        self.goal = np.asarray(place.pose.xyz, float)
        if "yaw" in place.free_axes:
            self.dyaw = 0.0
        else:
            rg = quat_to_matrix(place.pose.quat)
            self.dyaw = (_yaw(rg) - _yaw(self.r0) + math.pi) % (2 * math.pi) - math.pi
        self.dist = float(np.linalg.norm(self.goal[:2] - self.p0[:2]))
        self.n = max(1, int(math.ceil(max(self.dist / opt.step, abs(self.dyaw) / opt.yaw_step))))
        self.names = list(joints)
        self.weights = {nm: (opt.base_weight if nm in s.base_joints else 1.0) for nm in self.names}
        self.lo = np.array([self.body.limits[nm][0] for nm in self.names])
        self.hi = np.array([self.body.limits[nm][1] for nm in self.names])
        self.saved = self.w.get_q(self.body)
        self.rows = [np.array([self.saved[nm] for nm in self.names])]

    def run(self) -> tuple[int, str]:
        """Solve the steps in order until one fails; (steps reached, why it stopped)."""
        reached, why = 0, ""
        try:
            for i in range(1, self.n + 1):
                if self.t0.spent() > self.budget:
                    why = "evaluation budget exhausted"
                    break
                q, why = self._step(i)
                if q is None:
                    break
                self.rows.append(q)
                reached = i
        finally:
            self.w.set_q(self.body, self.saved)
        return reached, why

    def _step(self, i: int) -> tuple[np.ndarray | None, str]:
        """The waypoint of step ``i``: local IK seeded at the previous one, first candidate that
        passes the checks; (None, why) if none does."""
        opt = self.opt
        f = i / self.n
        xy = self.p0[:2] + f * (self.goal[:2] - self.p0[:2])
        rot = _rotz(f * self.dyaw) @ self.r0
        target = IKTarget(self.tip, (float(xy[0]), float(xy[1]), float(self.p0[2])), _quat(rot))
        prev = self.rows[-1]
        seed = dict(zip(self.names, prev))
        bounds = {nm: (v - opt.seed_radius, v + opt.seed_radius) for nm, v in seed.items()}
        ik = IKOptions(restarts=opt.seeds, max_iters=40, check_collision=True,
                       max_evaluations=max(MIN_SEARCH, self.budget - self.t0.spent()))
        r = solve_ik(self.w, self.body, self.names, target, rng=self.runner.rng, seed=seed,
                     seed_bounds=bounds, options=ik, weights=self.weights,
                     n_solutions=min(3, opt.seeds + 1))
        if not r.success:
            return None, r.reason
        why = ""
        for cand in r.candidates:
            q = np.clip(np.array([cand[nm] for nm in self.names]), self.lo, self.hi)
            why = self._reject(prev, q)
            if not why:
                return q, ""
        return None, why

    def _reject(self, prev: np.ndarray, q: np.ndarray) -> str:
        """Why the motion ``prev`` -> ``q`` is not a push step ("" if it is one)."""
        opt = self.opt
        if float(np.max(np.abs(q - prev))) > opt.max_joint_step:
            return "a step would jump in joint space"
        if not all(self._planar_ok(prev + k / (opt.between + 1) * (q - prev))
                   for k in range(1, opt.between + 1)):
            return "the object would leave the floor plane between waypoints"
        if not self.w.check_motion(self.body, self.names, prev, q):
            return "the motion between waypoints collides"
        return ""

    def _planar_ok(self, q: np.ndarray) -> bool:
        self.w.set_q_array(self.body, self.names, q)
        p, qq = self.w.link_pose(self.body, self.tip)
        r = quat_to_matrix(qq)
        tilt = math.acos(max(-1.0, min(1.0, float(r[:, 2] @ self.r0[:, 2]))))
        return abs(p[2] - self.p0[2]) <= self.opt.z_tol and tilt <= self.opt.tilt_tol


# ---------------------------------------------------------------------------------------- handlers
def register(registry: HandlerRegistry) -> None:
    """Put the tool-use handlers in front of the general ``place-vkc``, ``place`` and ``move``."""
    registry.register("place-vkc", push_place, when=is_pushed_place)
    registry.register("place", push_place, when=is_pushed_place)
    registry.register("move", tool_move, when=is_tool_move)


def is_pushed_place(runner, args: list[str], next_action: str | None = None) -> bool:
    """The place's object is held through a tool (``place-vkc o s vkc`` or ``place o s b``)."""
    s = runner.session
    return len(args) == 3 and args[0] in s.vkc.attached and \
        held_through_tool(s, args[0]) is not None


def push_place(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """The place of an object held through a tool as a planar push; detaches it on success.

    ``place-vkc`` pushes with the whole body, the conventional ``place`` with the arm alone."""
    t0 = runner.start()
    s = runner.session
    obj = s.object_spec(args[0], label)
    place = task_place(s, label, args[1])
    whole_body = label.startswith("(place-vkc ")
    joints = s.robot_joints if whole_body else s.arm_joints
    kind = "place-pushed" if whole_body else "arm-place-pushed"
    out = push_to_place(runner, label, obj, place, joints, t0, kind=kind)
    if out.success:
        s.detach(obj.name)
        out.state_after = s.state()
    return out


def _tool_pick_object(runner, args: list[str], next_action: str | None):
    """The object the next action picks through the held tool from the base pose ``args[1]``
    (None if ``(move b1 b2)`` is not followed by such a pick)."""
    if not next_action or len(args) != 2:
        return None
    try:
        nname, nargs = parse_action(next_action)
    except MotionError:
        return None
    if nname != "pick" or len(nargs) != 3 or nargs[2] != args[1]:
        return None
    s = runner.session
    held = list(s.vkc.attached)
    if not held or s.object_spec(held[-1]).kind != "tool":
        return None
    try:
        obj = s.object_spec(nargs[0])
    except MotionError:
        return None
    if obj.name in held or obj.grasp is None or obj.name not in s.world.bodies:
        return None
    return obj


def is_tool_move(runner, args: list[str], next_action: str | None = None) -> bool:
    """``(move b1 b2)`` followed by a pick, from ``b2``, of an object through the held tool."""
    return _tool_pick_object(runner, args, next_action) is not None


def tool_move(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """The conventional ``(move b1 b2)`` that brings a held tool to the object the next action
    picks through it.

    The base pose is sampled with the same whole-body IK as every other base pose, for the *tool's*
    tip at the object's grasp (the baseline's own sampling targets the place pose for any held
    object, which for a tool means putting the tool where the object lies); then the base alone
    drives there with the arm as it is, as every ``move`` does.
    """
    t0 = runner.start()
    s = runner.session
    obj = _tool_pick_object(runner, args, next_action)
    tool = s.vkc.attached[-1]
    acm = s.allow_grasp(obj.name)
    try:
        xyz, quat = runner.grasp_target(obj)
        goals, why, t_ik = runner.ik_goals(s.robot_joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                                           seed_bounds=runner.base_seed_bounds(xyz))
    finally:
        s.restore_acm(acm)
    if not goals:
        return runner.fail(label, "move-base", f"no base pose lets the held {tool!r} reach "
                           f"{obj.name!r}: {why}", t0, ik_time_s=t_ik)
    base = s.base_joints
    base_goals = [{n: g[n] for n in base} for g in goals]
    res = runner.plan_to(base, base_goals, t0, runner.base_bounds(s.vkc.q, base_goals))
    if not res.success:
        return runner.fail(label, "move-base", res.reason, t0, ik_time_s=t_ik)
    out = runner.result(label, "move-base", base, res.path, t0, ik_time_s=t_ik, rrt_time_s=res.time_s)
    s.set_q(dict(zip(base, res.path[-1])))
    runner.baseline.arm_plan = None  # the baseline's stored arm plan belongs to its own base samples
    out.state_after = s.state()
    return out
