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
        time_budget_s: wall-time limit (s).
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
    """

    step: float = 0.02
    min_step: float = 0.0025
    grasp_pos_tol: float = 0.005
    grasp_rot_tol: float = 0.05
    max_joint_step: float = 0.12
    interior_checks: int = 3
    time_budget_s: float = 10.0
    weights: Mapping[str, float] = field(default_factory=dict)
    alt_weights: Sequence[Mapping[str, float]] = ()
    perturbations: int = 20
    perturbation: float = 0.15
    push_iters: int = 6
    push_clearance: float = 0.02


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
    opt = options or ContinuationOptions()
    t0 = time.perf_counter()
    names = list(robot_joints) + [object_joint]
    if object_joint not in body.joints:
        raise MotionError(f"continuation: body {body.name!r} has no joint {object_joint!r}")
    lo, hi = body.limits[object_joint]
    if not lo - 1e-9 <= goal <= hi + 1e-9:
        raise MotionError(f"continuation: goal {goal:g} of joint {object_joint!r} is outside its "
                          f"limits [{lo:g}, {hi:g}]")
    saved = world.get_q(body)
    if tip_pose is None:
        tip_pose = world.link_pose(body, tip_link)
    tpos, torn = (np.asarray(tip_pose[0], float), np.asarray(tip_pose[1], float))
    target = IKTarget(tip_link, tpos, torn)
    ik_opt = IKOptions(max_iters=30, restarts=0, check_collision=False, max_step=0.1)

    def solve_step(seed_q: np.ndarray, v_new: float, weights) -> tuple[np.ndarray | None, str]:
        """Closed-chain IK at object value ``v_new`` from ``seed_q``; repulsion if it collides."""
        nonlocal ik_calls
        qn = seed_q
        w = dict(weights)
        for k in range(opt.push_iters + 1):
            world.set_q_array(body, names, np.append(qn, v_new))
            ik = solve_ik(world, body, robot_joints, target, rng=rng,
                          seed=dict(zip(robot_joints, qn)), options=ik_opt, weights=w)
            ik_calls += 1
            if not ik.success:
                return None, ik.reason
            qn = np.array([ik.q[n] for n in robot_joints])
            world.set_q_array(body, names, np.append(qn, v_new))
            cs = world.contacts(first=True)
            if not cs:
                return qn, ""
            why = f"in collision ({cs[0]})"
            if k == opt.push_iters:
                break
            dq = _repulsion(world, body, robot_joints, cs[0], opt.push_clearance)
            if dq is None:
                break
            qn = qn + dq
            # the joints the push used become dear, so re-closing the chain does not undo it
            rel = np.abs(dq) / max(float(np.max(np.abs(dq))), 1e-12)
            w = {n: weights.get(n, 1.0) * (1.0 + 50.0 * r) for n, r in zip(robot_joints, rel)}
        return None, why

    q = np.array([saved[n] for n in robot_joints])
    v = float(saved[object_joint])
    rows = [np.append(q, v)]
    max_err = [0.0, 0.0]
    step = opt.step
    ik_calls = 0
    reason = ""

    def closure(qr: np.ndarray, val: float) -> tuple[float, float]:
        world.set_q_array(body, names, np.append(qr, val))
        return link_pose_error(world, body, tip_link, tpos, torn)

    try:
        e0 = closure(q, v)
        max_err = [e0[0], e0[1]]
        if e0[0] > opt.grasp_pos_tol or e0[1] > opt.grasp_rot_tol:
            reason = (f"the chain is not closed at the start (object base off by "
                      f"{e0[0] * 1000:.1f} mm, {e0[1]:.3f} rad)")
            return _result(False, names, rows, reason, v, max_err, t0, ik_calls)
        world.set_q_array(body, names, rows[0])
        if world.in_collision():
            reason = f"start in collision ({world.contacts(first=True)[0]})"
            return _result(False, names, rows, reason, v, max_err, t0, ik_calls)
        perturbed = 0
        while abs(goal - v) > 1e-9:
            if time.perf_counter() - t0 > opt.time_budget_s:
                reason = f"timeout after {opt.time_budget_s:g} s at {object_joint} = {v:.4f}"
                break
            dv = float(np.clip(goal - v, -step, step))
            v_new = v + dv
            world.set_q_array(body, names, np.append(q, v_new))
            seed = q
            weights = opt.weights
            n_alt = len(opt.alt_weights)
            if step <= opt.min_step and perturbed:
                if perturbed <= n_alt:
                    weights = opt.alt_weights[perturbed - 1]
                else:
                    seed = q + rng.uniform(-opt.perturbation, opt.perturbation, len(q))
            q_new, why = solve_step(seed, v_new, weights)
            ok = q_new is not None
            if ok and np.max(np.abs(q_new - q)) > opt.max_joint_step:
                ok, why = False, "joint jump"
            if ok:
                a, b = np.append(q, v), np.append(q_new, v_new)
                errs = []
                for k in range(1, opt.interior_checks + 1):
                    row = a + (b - a) * (k / (opt.interior_checks + 1))
                    errs.append(closure(row[:-1], row[-1]))
                errs.append(closure(q_new, v_new))
                pe, re = max(e[0] for e in errs), max(e[1] for e in errs)
                if pe > opt.grasp_pos_tol or re > opt.grasp_rot_tol:
                    ok, why = False, f"chain opens between waypoints ({pe * 1000:.1f} mm, {re:.3f} rad)"
            if ok and not world.check_motion(body, names, a, b):
                ok, why = False, "collision between waypoints"
            if ok:
                rows.append(b)
                max_err = [max(max_err[0], pe), max(max_err[1], re)]
                q, v = q_new, v_new
                step = min(opt.step, step * 1.5)
                perturbed = 0
                continue
            if step > opt.min_step:
                step = max(opt.min_step, step / 2)
                continue
            perturbed += 1
            if perturbed > opt.perturbations + len(opt.alt_weights):
                reason = (f"constraint violated: cannot advance {object_joint} beyond {v:.4f} "
                          f"(goal {goal:g}) with the chain closed and collision-free ({why})")
                break
        success = not reason
        return _result(success, names, rows, reason, v, max_err, t0, ik_calls)
    finally:
        world.set_q(body, saved)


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


def _repulsion(world: World, body: Body, joints: Sequence[str], contact, clearance: float):
    """Joint step moving the VKC-side point of ``contact`` out along the contact normal."""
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
    if m > 0.1:
        dq *= 0.1 / m
    return dq
