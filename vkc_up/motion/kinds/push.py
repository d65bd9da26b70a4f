"""Tool use: the place of an object held through a tool is a planar push.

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

:class:`PushedPlaceVkc` and :class:`PushedPlace` are special cases of ``place-vkc`` and ``place``
(:meth:`applies <PushedPlaceVkc.applies>`: the object is held through a tool), tried before the
general kinds, which know nothing of them.
"""

from __future__ import annotations

import math

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from vkc_up.motion.budget import MIN_SEARCH
from vkc_up.motion.ik import IKOptions, IKTarget, quat_to_matrix, solve_ik
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.registry import task_place
from vkc_up.motion.results import ActionKind, ActionResult, FailureCause, PushFacts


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


def push_to_place(ctx, label: str, obj, place, joints: Sequence[str], t0, *,
                  kind: str = ActionKind.PLACE_PUSHED, options: PushOptions | None = None) -> ActionResult:
    """Push the held ``obj`` (through a tool) along the floor to ``place``; sets the end state.

    Args:
        ctx: the action's :class:`~vkc_up.motion.kinds.context.ActionContext`.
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
    push = _PlanarPush(ctx, obj, place, joints, t0, options or PushOptions())
    if abs(push.goal[2] - push.p0[2]) > push.opt.height_tol:
        return ctx.fail(label, kind, f"{obj.name!r} is pushed through a tool along the floor at "
                           f"z = {push.p0[2]:.3f} m; place {place.name!r} is at "
                           f"z = {push.goal[2]:.3f} m", t0, cause=FailureCause.BAD_INPUT)
    reached, why = push.run()
    goal, p0, n = push.goal, push.p0, push.n
    if reached < n:
        at = p0[:2] + reached / n * (goal[:2] - p0[:2])
        cause = FailureCause.BUDGET_EXHAUSTED if push.out_of_budget else \
            FailureCause.CONSTRAINT_VIOLATED
        return ctx.fail(label, kind, f"cannot push {obj.name!r} beyond ({at[0]:.2f}, {at[1]:.2f}) "
                           f"toward {place.name!r} ({goal[0]:.2f}, {goal[1]:.2f}) with z, roll and "
                           f"pitch held: {why}", t0, cause=cause, push=PushFacts(pushed_steps=reached, steps=n))
    path = np.asarray(push.rows)
    out = ctx.result(label, kind, push.names, path, t0,
                     push=PushFacts(pushed_steps=n, distance_m=push.dist))
    ctx.session.set_q(dict(zip(push.names, path[-1])))
    return out


class _PlanarPush:
    """The waypoints of one push (see the module docstring): the straight planar line cut into
    ``n`` steps, each solved by local IK from the previous waypoint and checked."""

    def __init__(self, ctx, obj, place, joints: Sequence[str], t0,
                 opt: PushOptions) -> None:
        self.ctx, self.opt, self.t0 = ctx, opt, t0
        self.out_of_budget = False
        s = ctx.session
        self.w, self.body = s.world, s.body
        self.tip = s.vkc.tip_link
        self.budget = ctx.options.budget.evaluations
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
                    self.out_of_budget = True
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
        r = solve_ik(self.w, self.body, self.names, target, rng=self.ctx.rng, seed=seed,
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


# ------------------------------------------------------------------------------------------ kinds
def is_pushed_place(session, args) -> bool:
    """The place's object is held through a tool (``place-vkc o s vkc`` or ``place o s b``)."""
    return len(args) == 3 and args[0] in session.vkc.attached and \
        held_through_tool(session, args[0]) is not None


class PushedPlaceVkc(Kind):
    """``(place-vkc o s vkc)`` of an object held through a tool: a whole-body planar push."""

    name, arity, form = "place-vkc", 3, "(place-vkc o s vkc)"
    whole_body = True
    result_kind = ActionKind.PLACE_PUSHED

    def applies(self, session, call, next_call) -> bool:
        return is_pushed_place(session, call.args)

    def plan(self, ctx, label: str, args: list[str], next_call) -> ActionResult:
        t0 = ctx.start()
        s = ctx.session
        obj = s.object_spec(args[0], label)
        place = task_place(s, label, args[1])
        joints = s.robot_joints if self.whole_body else s.arm_joints
        out = push_to_place(ctx, label, obj, place, joints, t0, kind=self.result_kind)
        if out.success:
            s.detach(obj.name)
            out.state_after = s.state()
        return out


class PushedPlace(PushedPlaceVkc):
    """``(place o s b)`` of an object held through a tool: the push with the arm alone."""

    name, form = "place", "(place o s b)"
    whole_body = False
    result_kind = ActionKind.ARM_PLACE_PUSHED


KINDS = (PushedPlaceVkc, PushedPlace)
