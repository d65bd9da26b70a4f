"""Closed-chain motion for articulated objects: continuation along the object joint.

After ``pick-vkc`` on a handle, the VKC runs world -> base -> arm -> handle -> ... -> object base, so
the object's base link is the chain's tip. ``place-vkc`` of an articulated object asks for a value of
the object joint (the task goal ``f_task(q_T) = q_obj``, Eq. 4 with k = 1) while the chain stays
closed (Eq. 3, ``h_chain(q_t) = 0`` at every t): the object's base must not move, which is the same as
"the handle stays in the gripper".

This module follows that constraint manifold by continuation: the object joint advances in small
steps; at every step the robot joints are solved by verified IK (warm-started at the previous
waypoint, weighted so that the base can take over as the arm stretches) for the tip at its fixed pose;
a step is accepted only if the IK verifies (1 mm / 0.01 rad), the waypoint is collision-free, no joint
jumps more than ``max_joint_step``, the straight motion from the previous waypoint is collision-free
(continuous check) and the chain stays closed within the grasp tolerance (5 mm / 0.05 rad) at interior
points of that motion. Otherwise the step is halved; at the smallest step a few perturbed seeds are
tried before giving up with the object value reached and the reason.

OMPL's constrained planning (ProjectedStateSpace) is not used: its Python 2.x binding needs a
Constraint subclass whose ``function``/``jacobian`` callbacks are not exposed as overridable in the
installed nanobind stubs; continuation gives the same guarantee with waypoints we verify ourselves.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.ik import IKOptions, IKTarget, link_pose_error, point_jacobian, solve_ik
from vkc_up.motion.world import Body, World


@dataclass
class ContinuationOptions:
    """Options of :func:`follow_object_joint`.

    Attributes:
        step: largest object-joint increment per waypoint (m for prismatic, rad for revolute).
        min_step: smallest increment before perturbed seeds are tried.
        grasp_pos_tol: largest accepted deviation of the object's base position (m) anywhere on the
            path (checked at waypoints and interior points of each segment).
        grasp_rot_tol: the same for its orientation (rad).
        max_joint_step: largest change of any robot joint between consecutive waypoints.
        interior_checks: interior points per segment at which the chain closure is checked.
        max_evaluations: the continuation's budget in evaluations (IK iterations and collision
            checks, counted by the world's :class:`~vkc_up.motion.budget.WorkMeter`).
        weights: per-joint IK motion cost (a cheaper joint moves more; default 1).
        alt_weights: other weightings tried, in order, when a step fails at the smallest
            increment (e.g. a dearer base so the arm takes over when the base meets an obstacle).
        perturbations: perturbed seeds tried at the smallest step before failing.
        perturbation: size of those perturbations (rad / m).
        push_iters: when a step's IK solution collides, up to this many repulsion steps: the
            colliding point is moved out along the contact normal (by penetration +
            ``push_clearance``) with a damped-least-squares step on its Jacobian, then the closed
            chain is re-solved from there.
        push_clearance: clearance aimed at by a repulsion step (m).
        escapes: when stuck, up to this many *self-motions*: a different closed-chain, collision-free
            IK solution at the next object value is sampled near the current one (seeds within
            ``escape_seeds`` rad / m) and reached by a projected walk (small steps towards it, each
            re-closed by IK, collision- and closure-checked) with the object joint held.
        escape_seeds: seed spread of the alternative solutions.
        guide: robot joint values (by name, typically the base x, y, yaw) to arrive near at the goal
            object value: the reference for these joints moves linearly from their start values
            to ``guide`` as the object joint goes from its start value to the goal; each step's IK
            seed moves them towards the reference by at most ``guide_rate``, and they cost
            ``guide_weight`` times more in the IK, so the other joints close the chain. Least-norm
            continuation alone leaves the base where it is until the arm is stretched, and a base
            that must cross a doorway while the door swings is then in the wrong place; the
            guide comes from a closed-chain IK solution at the goal value (see
            :meth:`vkc_up.motion.kinds.strategy.SamplingPlanner.operate`). Empty = no guide.
        guide_path: instead of one end value, reference waypoints ``(object value, {joint:
            value})`` in the order the object joint passes them (e.g. coarse closed-chain IK
            solutions every 0.25 rad); the reference is piecewise linear in the object value
            through them, from the start values. All waypoints must name the same joints.
        guide_rate: largest move of a guided joint's seed towards its reference per waypoint.
        guide_weight: IK weight factor of the guided joints.
    """

    step: float = 0.02
    min_step: float = 0.0025
    grasp_pos_tol: float = 0.005
    grasp_rot_tol: float = 0.05
    max_joint_step: float = 0.12
    interior_checks: int = 3
    max_evaluations: int = 60_000
    weights: Mapping[str, float] = field(default_factory=dict)
    alt_weights: Sequence[Mapping[str, float]] = ()
    perturbations: int = 20
    perturbation: float = 0.15
    push_iters: int = 6
    push_clearance: float = 0.02
    escapes: int = 4
    escape_seeds: float = 0.6
    guide: Mapping[str, float] = field(default_factory=dict)
    guide_path: Sequence[tuple[float, Mapping[str, float]]] = ()
    guide_rate: float = 0.05
    guide_weight: float = 20.0


@dataclass
class ContinuationResult:
    """Outcome of :func:`follow_object_joint`.

    Attributes:
        success: the goal value was reached.
        joint_names: path columns (robot joints, then the object joint).
        path: (N, dof) waypoints (also on failure: the part that was followed).
        reason: why it stopped short ("" on success).
        reached: object joint value at the last waypoint.
        max_grasp_error: largest (position, angle) closure error over waypoints and interior checks.
        time_s: wall time.
    """

    success: bool
    joint_names: list[str]
    path: np.ndarray
    reason: str = ""
    reached: float = 0.0
    max_grasp_error: tuple[float, float] = (0.0, 0.0)
    time_s: float = 0.0
    ik_calls: int = 0


class _Closed:
    """The closed chain as the continuation sees it: set a state, the IK target, the closure error,
    the continuous motion check. Two forms: the object inside the VKC body (attached, the tip held
    fixed) and the object as its own body (not attached: the EE follows the handle's pose)."""

    def __init__(self, world: World, body: Body, robot_joints: Sequence[str], obj_body: Body,
                 obj_joint: str, target_fn, link: str) -> None:
        self.world, self.body, self.joints = world, body, list(robot_joints)
        self.obj_body, self.obj_joint = obj_body, obj_joint
        self.target_fn, self.link = target_fn, link
        self.same = obj_body is body
        self.names = self.joints + [obj_joint] if self.same else self.joints

    def set(self, qr: np.ndarray, v: float) -> None:
        if self.same:
            self.world.set_q_array(self.body, self.names, np.append(qr, v))
        else:
            self.world.set_q_array(self.obj_body, [self.obj_joint], [v])
            self.world.set_q_array(self.body, self.joints, qr)

    def target(self, v: float) -> IKTarget:
        return self.target_fn(v)

    def closure(self, qr: np.ndarray, v: float) -> tuple[float, float]:
        t = self.target(v)
        self.set(qr, v)
        return link_pose_error(self.world, self.body, self.link, t.position, t.orientation)

    def motion_ok(self, a: np.ndarray, b: np.ndarray) -> bool:
        if self.same:
            return self.world.check_motion(self.body, self.names, a, b)
        # object not in the robot's body: robot and object move together, sub-stepped so that
        # neither moves any point more than the world's motion resolution (as the attached chain
        # is checked later)
        w = self.world
        n = max(w.motion_steps(self.body, self.joints, a[:-1], b[:-1]),
                w.motion_steps(self.obj_body, [self.obj_joint], a[-1:], b[-1:]))
        for k in range(1, n + 1):
            t = k / n
            w.set_q_array(self.obj_body, [self.obj_joint], [a[-1] + (b[-1] - a[-1]) * t])
            w.set_q_array(self.body, self.joints, a[:-1] + (b[:-1] - a[:-1]) * t)
            if w.in_collision():
                return False
        return True


def follow_object_joint(world: World, body: Body, robot_joints: Sequence[str], object_joint: str,
                        goal: float, tip_link: str, *, rng: np.random.Generator,
                        options: ContinuationOptions | None = None,
                        tip_pose: tuple[Sequence[float], Sequence[float]] | None = None
                        ) -> ContinuationResult:
    """Drive ``object_joint`` to ``goal`` keeping ``tip_link`` (the object's base) where it is.

    The body's current joint values are the start; they are restored before returning.

    Args:
        world: the world.
        body: the VKC body (robot joints and the object joint in one chain).
        robot_joints: the joints solved by IK at each step (e.g. base x, y, yaw and the arm).
        object_joint: the object joint driven to ``goal`` (VKC convention).
        goal: target value of ``object_joint``.
        tip_link: the link that must stay fixed (the object's base link).
        rng: random generator for the perturbed seeds.
        options: :class:`ContinuationOptions`.
        tip_pose: the fixed pose (default: the tip's pose now).

    Returns:
        ContinuationResult.
    """
    if object_joint not in body.joints:
        raise MotionError(f"continuation: body {body.name!r} has no joint {object_joint!r}")
    if tip_pose is None:
        tip_pose = world.link_pose(body, tip_link)
    fixed = IKTarget(tip_link, np.asarray(tip_pose[0], float), np.asarray(tip_pose[1], float))
    chain = _Closed(world, body, robot_joints, body, object_joint, lambda v: fixed, tip_link)
    return _continue(chain, goal, rng, options or ContinuationOptions())


def follow_handle(world: World, robot: Body, robot_joints: Sequence[str], obj: Body,
                  object_joint: str, goal: float, ee_link: str, attach_link: str,
                  grasp: np.ndarray, *, rng: np.random.Generator,
                  options: ContinuationOptions | None = None) -> ContinuationResult:
    """The same closed-chain continuation with the object *not* attached (its own body).

    The end effector follows ``world_T_attach(q_obj) * grasp`` as ``object_joint`` (the object's own
    convention) goes to ``goal``. Used to look ahead (e.g. to choose a grasp configuration from
    which the opening is feasible); the motion checks between waypoints move robot and object
    together, and the closure is checked at a few interior points per step, so a path from here is
    re-verified densely on the attached chain before it is used.
    """
    from vkc_up.kinematics import se3

    if object_joint not in obj.joints:
        raise MotionError(f"continuation: body {obj.name!r} has no joint {object_joint!r}")

    def target(v: float) -> IKTarget:
        world.set_q_array(obj, [object_joint], [v])
        T = se3.pose_to_matrix(*world.link_pose(obj, attach_link)) @ grasp
        xyz, quat = se3.matrix_to_pose(T)
        return IKTarget(ee_link, xyz, quat)

    chain = _Closed(world, robot, robot_joints, obj, object_joint, target, ee_link)
    saved = world.get_q(obj)
    try:
        return _continue(chain, goal, rng, options or ContinuationOptions())
    finally:
        world.set_q(obj, saved)


def _continue(chain: _Closed, goal: float, rng: np.random.Generator,
              opt: ContinuationOptions) -> ContinuationResult:
    """The continuation loop (see the module docstring) on a :class:`_Closed` chain."""
    return _Continuation(chain, goal, rng, opt).run()


class _Continuation:
    """One continuation along the object joint: the state the loop's steps share (the path so far,
    the step size, recovery counters) and the steps themselves."""

    def __init__(self, chain: _Closed, goal: float, rng: np.random.Generator,
                 opt: ContinuationOptions) -> None:
        self.chain, self.goal, self.rng, self.opt = chain, goal, rng, opt
        self.world, self.body, self.joints = chain.world, chain.body, chain.joints
        self.t0 = time.perf_counter()
        self.mark = self.world.meter.count
        self.names = list(self.joints) + [chain.obj_joint]
        lo, hi = chain.obj_body.limits[chain.obj_joint]
        if not lo - 1e-9 <= goal <= hi + 1e-9:
            raise MotionError(f"continuation: goal {goal:g} of joint {chain.obj_joint!r} is outside "
                              f"its limits [{lo:g}, {hi:g}]")
        self.saved = self.world.get_q(self.body)
        self.ik_opt = IKOptions(max_iters=30, restarts=0, check_collision=False, max_step=0.1)
        self.q = np.array([self.saved[n] for n in self.joints])
        self.v = float(self.world.get_q(chain.obj_body, [chain.obj_joint])[chain.obj_joint])
        self._set_guide()
        self.rows = [np.append(self.q, self.v)]
        self.max_err = [0.0, 0.0]
        self.step = opt.step
        self.ik_calls = 0

    def _set_guide(self) -> None:
        """The guide's reference as arrays over the object value (see ``guide_path``)."""
        opt, joints = self.opt, self.joints
        pts = list(opt.guide_path) if opt.guide_path else \
            ([(self.goal, opt.guide)] if opt.guide else [])
        self.g_names = list(pts[0][1]) if pts else []
        for _v, pt in pts:
            unknown = [n for n in pt if n not in joints]
            if unknown or sorted(pt) != sorted(self.g_names):
                raise MotionError(f"continuation: guide waypoint names joints {sorted(pt)}; expected "
                                  f"the same solved joints at every waypoint (robot joints: "
                                  f"{list(joints)})")
        self.g_idx = np.array([joints.index(n) for n in self.g_names], int)
        self.v_start = self.v
        self.g_v = np.array([self.v] + [float(pv) for pv, _ in pts])
        self.g_q = np.array([self.q[self.g_idx]] + [[float(pt[n]) for n in self.g_names]
                                                    for _, pt in pts]) \
            if len(self.g_idx) else np.zeros((1, 0))
        self.g_dir = 1.0 if self.goal >= self.v else -1.0

    def guided(self, seed_q: np.ndarray, v_new: float, weights):
        """The seed moved towards the guide's reference at ``v_new``, and the weights with the
        guided joints made dear."""
        if not len(self.g_idx):
            return seed_q, weights
        u = self.g_dir * (self.g_v - self.v_start)  # increasing along the motion
        x = self.g_dir * (v_new - self.v_start)
        ref = np.array([np.interp(x, u, self.g_q[:, k]) for k in range(len(self.g_idx))])
        out = np.array(seed_q, float)
        out[self.g_idx] += np.clip(ref - out[self.g_idx], -self.opt.guide_rate, self.opt.guide_rate)
        w = dict(weights)
        for n in self.g_names:
            w[n] = w.get(n, 1.0) * self.opt.guide_weight
        return out, w

    def solve_step(self, seed_q: np.ndarray, v_new: float, weights) -> tuple[np.ndarray | None, str]:
        """Closed-chain IK at object value ``v_new`` from ``seed_q``; repulsion if it collides."""
        chain, world, joints, opt = self.chain, self.world, self.joints, self.opt
        qn = seed_q
        w = dict(weights)
        target = chain.target(v_new)
        why = ""
        for k in range(opt.push_iters + 1):
            chain.set(qn, v_new)
            ik = solve_ik(world, self.body, joints, target, rng=self.rng,
                          seed=dict(zip(joints, qn)), options=self.ik_opt, weights=w)
            self.ik_calls += 1
            if not ik.success:
                return None, ik.reason
            qn = np.array([ik.q[n] for n in joints])
            chain.set(qn, v_new)
            cs = world.contacts(first=True)
            if not cs:
                return qn, ""
            why = f"in collision ({cs[0]})"
            if k == opt.push_iters:
                break
            dq = _repulsion(world, self.body, joints, cs[0], opt.push_clearance)
            if dq is None:
                break
            qn = qn + dq
            # the joints the push used become dear, so re-closing the chain does not undo it
            rel = np.abs(dq) / max(float(np.max(np.abs(dq))), 1e-12)
            w = {n: weights.get(n, 1.0) * (1.0 + 50.0 * r) for n, r in zip(joints, rel)}
        return None, why

    def result(self, reason: str) -> ContinuationResult:
        return _result(not reason, self.names, self.rows, reason, self.v, self.max_err, self.t0,
                       self.ik_calls)

    def run(self) -> ContinuationResult:
        obj_saved = self.world.get_q(self.chain.obj_body)
        try:
            reason = self._start_problem()
            return self.result(reason or self._loop())
        finally:
            self.world.set_q(self.body, self.saved)
            self.world.set_q(self.chain.obj_body, obj_saved)

    def _start_problem(self) -> str:
        """Why the continuation cannot start here ("" if it can)."""
        opt = self.opt
        e0 = self.chain.closure(self.q, self.v)
        self.max_err = [e0[0], e0[1]]
        if e0[0] > opt.grasp_pos_tol or e0[1] > opt.grasp_rot_tol:
            return (f"the chain is not closed at the start (object base off by "
                    f"{e0[0] * 1000:.1f} mm, {e0[1]:.3f} rad)")
        self.chain.set(self.q, self.v)
        if self.world.in_collision():
            return f"start in collision ({self.world.contacts(first=True)[0]})"
        return ""

    def _loop(self) -> str:
        """Step towards the goal, halving the step on failure and recovering at the smallest one
        (alternative weights, perturbed seeds, escapes); the reason it stopped, "" at the goal."""
        opt, goal = self.opt, self.goal
        perturbed = 0
        escapes_left = opt.escapes
        n_alt = len(opt.alt_weights)
        while abs(goal - self.v) > 1e-9:
            if self.world.meter.since(self.mark) > opt.max_evaluations:
                return (f"budget of {opt.max_evaluations} evaluations spent at "
                        f"{self.chain.obj_joint} = {self.v:.4f}")
            v_new = self.v + float(np.clip(goal - self.v, -self.step, self.step))
            seed, weights = self.q, opt.weights
            if self.step <= opt.min_step and perturbed:
                if perturbed <= n_alt:
                    weights = opt.alt_weights[perturbed - 1]
                else:
                    seed = self.q + self.rng.uniform(-opt.perturbation, opt.perturbation,
                                                     len(self.q))
            seed, weights = self.guided(seed, v_new, weights)
            why = self._advance(seed, v_new, weights)
            if not why:
                self.step = min(opt.step, self.step * 1.5)
                perturbed = 0
                continue
            if self.step > opt.min_step:
                self.step = max(opt.min_step, self.step / 2)
                continue
            perturbed += 1
            if perturbed == 1 + n_alt and escapes_left > 0:
                escapes_left -= 1
                if self._escape(v_new):
                    perturbed = 0
                    self.step = opt.step
                    continue
            if perturbed > opt.perturbations + n_alt:
                return (f"constraint violated: cannot advance {self.chain.obj_joint} beyond "
                        f"{self.v:.4f} (goal {goal:g}) with the chain closed and collision-free "
                        f"({why})")
        return ""

    def _advance(self, seed: np.ndarray, v_new: float, weights) -> str:
        """One step to ``v_new``: IK, joint-jump, interior closure and motion checks; on success
        the row is added ("" returned), else why not."""
        opt, closure = self.opt, self.chain.closure
        q_new, why = self.solve_step(seed, v_new, weights)
        if q_new is None:
            return why
        if np.max(np.abs(q_new - self.q)) > opt.max_joint_step:
            return "joint jump"
        a, b = np.append(self.q, self.v), np.append(q_new, v_new)
        errs = []
        for k in range(1, opt.interior_checks + 1):
            row = a + (b - a) * (k / (opt.interior_checks + 1))
            errs.append(closure(row[:-1], row[-1]))
        errs.append(closure(q_new, v_new))
        pe, re = max(e[0] for e in errs), max(e[1] for e in errs)
        if pe > opt.grasp_pos_tol or re > opt.grasp_rot_tol:
            return f"chain opens between waypoints ({pe * 1000:.1f} mm, {re:.3f} rad)"
        if not self.chain.motion_ok(a, b):
            return "collision between waypoints"
        self.rows.append(b)
        self.max_err = [max(self.max_err[0], pe), max(self.max_err[1], re)]
        self.q, self.v = q_new, v_new
        return ""

    def _escape(self, v_new: float) -> bool:
        """A self-motion at the current value towards a solution at ``v_new`` (see
        :func:`_escape`); its rows are added on success."""
        walk = _escape(self.chain, self.q, self.v, v_new, self.rng, self.opt, self.solve_step)
        if walk is None:
            return False
        self.rows.extend(walk)
        self.q = walk[-1][:-1]
        e_w = [self.chain.closure(r[:-1], r[-1]) for r in walk]
        self.max_err = [max(self.max_err[0], max(e[0] for e in e_w)),
                        max(self.max_err[1], max(e[1] for e in e_w))]
        return True


def _result(success: bool, names: list[str], rows: list[np.ndarray], reason: str, v: float,
            err: Sequence[float], t0: float, ik_calls: int) -> ContinuationResult:
    return ContinuationResult(success, names, np.array(rows), reason, v, (float(err[0]), float(err[1])),
                              time.perf_counter() - t0, ik_calls)


def closure_errors(world: World, body: Body, names: Sequence[str], path: np.ndarray, tip_link: str,
                   tip_pose: tuple[Sequence[float], Sequence[float]], lin_step: float = 0.01,
                   ang_step: float = 0.01) -> tuple[float, float]:
    """Independent dense re-check of a closed-chain path: largest (position, angle) error of the tip.

    Every segment is subdivided so that no joint moves more than ``lin_step`` (prismatic) or
    ``ang_step`` (revolute) between checked states.
    """
    saved = world.get_q(body)
    steps = np.array([lin_step if body.joint_type[n] == "prismatic" else ang_step for n in names])
    worst = [0.0, 0.0]
    try:
        for i in range(len(path)):
            a = path[max(i - 1, 0)]
            b = path[i]
            n = max(1, int(math.ceil(float(np.max(np.abs(b - a) / steps)))))
            for k in range(1, n + 1):
                world.set_q_array(body, names, a + (b - a) * (k / n))
                pe, re = link_pose_error(world, body, tip_link, tip_pose[0], tip_pose[1])
                worst = [max(worst[0], pe), max(worst[1], re)]
    finally:
        world.set_q(body, saved)
    return worst[0], worst[1]


def _repulsion(world: World, body: Body, joints: Sequence[str], contact, clearance: float,
               max_step: float = 0.1):
    """Joint step moving the VKC-side point of ``contact`` out along the contact normal by its
    penetration plus ``clearance`` (each joint moves at most ``max_step``)."""
    n = np.asarray(contact.normal, float)
    if n.shape != (3,) or not np.linalg.norm(n) > 0:
        return None
    if contact.body_a == body.uid:
        link, point, direction = contact.link_a, contact.point_a, n
    elif contact.body_b == body.uid:
        link, point, direction = contact.link_b, contact.point_b, -n
    else:
        return None
    j = point_jacobian(world, body, link, point, joints)
    dx = direction * (max(0.0, -contact.distance) + clearance)
    dq = j.T @ np.linalg.solve(j @ j.T + 1e-4 * np.eye(3), dx)
    m = float(np.max(np.abs(dq)))
    if m > max_step:
        dq *= max_step / m
    return dq


def _escape(chain: _Closed, q: np.ndarray, v: float, v_next: float, rng: np.random.Generator,
            opt: ContinuationOptions, solve_step) -> list[np.ndarray] | None:
    """Self-motion at object value ``v`` to a configuration from which ``v_next`` is reachable.

    Returns the rows of the walk (object joint = ``v``), or None.
    """
    world, body, robot_joints = chain.world, chain.body, chain.joints
    closure = chain.closure
    lo = {n: (float(x) - opt.escape_seeds, float(x) + opt.escape_seeds)
          for n, x in zip(robot_joints, q)}
    chain.set(q, v_next)
    alt = solve_ik(world, body, robot_joints, chain.target(v_next), rng=rng, seed_bounds=lo,
                   options=IKOptions(max_iters=40, restarts=25, check_collision=True),
                   n_solutions=3)
    for cand in alt.candidates:
        q_alt = np.array([cand[n] for n in robot_joints])
        rows = []
        cur = q.copy()
        for _ in range(int(np.max(np.abs(q_alt - q)) / (0.5 * opt.max_joint_step)) + 10):
            d = q_alt - cur
            m = float(np.max(np.abs(d)))
            if m < 1e-3:
                break
            seed = cur + d * min(1.0, 0.5 * opt.max_joint_step / m)
            nxt, _why = solve_step(seed, v, opt.weights)
            if nxt is None or np.max(np.abs(nxt - cur)) > opt.max_joint_step:
                rows = None
                break
            a, b = np.append(cur, v), np.append(nxt, v)
            errs = [closure(*(lambda r: (r[:-1], r[-1]))(a + (b - a) * (k / 4))) for k in (1, 2, 3)]
            if max(e[0] for e in errs) > opt.grasp_pos_tol or max(e[1] for e in errs) > opt.grasp_rot_tol \
                    or not chain.motion_ok(a, b):
                rows = None
                break
            rows.append(b)
            cur = nxt
            if float(np.max(np.abs(q_alt - cur))) < 0.02:
                break
        if rows:
            return rows
    return None
