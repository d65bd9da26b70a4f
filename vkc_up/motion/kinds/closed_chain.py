"""The closed-chain steps every strategy's ``operate`` shares: guides for the continuation
(coarse closed-chain IK solutions, or the closed-chain path handed on by the pick), that path
re-checked on the attached chain, and the continuation's weights.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from vkc_up.motion.articulated import closure_errors
from vkc_up.motion.budget import MIN_IK, MIN_SEARCH, Start
from vkc_up.motion.ik import IKTarget, solve_ik

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.kinds.context import ActionContext


def near_ik(ctx: ActionContext, q_from: Mapping[str, float], target: IKTarget, *, budget: int,
            spread: float = 0.4, joints: Sequence[str] | None = None,
            n_solutions: int = 3) -> dict[str, float] | None:
    """A verified, collision-free IK solution for ``target`` near ``q_from``: seeded at it first,
    then at random within ``spread`` (m / rad) of it; the base is dear (5 times an arm joint),
    so a seed's base stays where it was drawn and the arm does the reaching; of up to
    ``n_solutions`` found, the nearest (L1); None if none within ``budget`` evaluations."""
    s = ctx.session
    joints = list(joints or s.robot_joints)
    ik_opt = replace(ctx.options.ik, max_evaluations=max(MIN_IK, int(budget)), restarts=40)
    bounds = {n: (q_from[n] - spread, q_from[n] + spread) for n in joints}
    weights = {n: 5.0 for n in s.base_joints if n in joints}
    r = solve_ik(s.world, s.body, joints, target, rng=ctx.rng,
                 seed={n: q_from[n] for n in joints}, seed_bounds=bounds, options=ik_opt,
                 weights=weights, n_solutions=n_solutions)
    if not r.success:
        return None
    return min(r.candidates, key=lambda q: sum(abs(q[n] - q_from[n]) for n in joints))


def coarse_guide(ctx: ActionContext, q_from: Mapping[str, float], v_from: float, v_to: float,
                 prepare, joints: Sequence[str], *, budget: int, layer: float = 0.25):
    """Coarse closed-chain solutions every ``layer`` (object units) from ``v_from`` to ``v_to``,
    each the nearest collision-free IK solution to the previous one (:func:`near_ik`), as a
    continuation ``guide_path``; None if a layer has none.

    Args:
        prepare: ``v -> IKTarget``: puts the object at value ``v`` and returns the chain's target.
    """
    t0 = Start.now(ctx.session.world.meter)
    n = max(1, int(math.ceil(abs(v_to - v_from) / layer - 1e-9)))
    q = dict(q_from)
    pts = []
    for k in range(1, n + 1):
        left = budget - t0.spent()
        if left <= MIN_IK:
            return None
        v = v_from + (v_to - v_from) * k / n
        tg = prepare(v)
        qn = near_ik(ctx, q, tg, budget=left / (n - k + 1) * 2, joints=joints)
        if qn is None:
            return None
        pts.append((v, {j: float(qn[j]) for j in joints}))
        q = {**q, **qn}
    return pts


def operate_guide(ctx: ActionContext, jname: str, goal: float, joints: Sequence[str], budget: int):
    """Guide for a forward closed-chain continuation of the attached object (:func:`coarse_guide`
    with the tip held at its pose); () if there is none."""
    s = ctx.session
    base = [n for n in s.base_joints if n in joints]
    if not ctx.options.guide_base or len(base) < 3 or budget <= MIN_SEARCH:
        return ()
    w, b = s.world, s.body
    saved = w.get_q(b)
    tip = s.vkc.tip_link
    xyz, quat = w.link_pose(b, tip)

    def prepare(v: float) -> IKTarget:
        w.set_q(b, {jname: v})
        return IKTarget(tip, xyz, quat)

    try:
        pts = coarse_guide(ctx, saved, saved[jname], goal, prepare, joints, budget=budget)
    finally:
        w.set_q(b, saved)
    return pts or ()


def plan_guide(ctx: ActionContext, obj, jname: str, joints: Sequence[str]):
    """The closed-chain plan handed on for ``obj`` (if any) as a continuation ``guide_path`` in
    VKC joint values: used when the path itself fails the re-check on the attached chain."""
    plan = ctx.handoff.chain_plan(obj.name)
    if plan is None:
        return ()
    rows, names = plan.rows, plan.names
    if list(names[:-1]) != list(joints):
        return ()
    e = ctx.session.joint_map.joints[jname]
    pts, last = [], None
    for row in rows[1:]:
        v = float(e.sign * row[-1] + e.offset)
        if last is None or abs(v - last) > 1e-6:
            pts.append((v, {n: float(x) for n, x in zip(joints, row[:-1])}))
            last = v
    if len(pts) >= 2 and (pts[-1][0] - pts[0][0]) * (pts[1][0] - pts[0][0]) < 0:
        return ()
    return pts


def planned_operate(ctx: ActionContext, obj, goal_vkc: float, jname: str, joints: Sequence[str]):
    """The closed-chain plan handed on for ``obj`` in VKC joints if it starts here, ends at
    ``goal_vkc`` and passes the attached-chain check (the plan is used up either way):
    ``(rows, names, (position error, angle error), tip link, tip pose)``, else None."""
    plan = ctx.handoff.take_chain_plan(obj.name)
    if plan is None:
        return None
    rows, names = plan.rows, list(plan.names)
    if list(names[:-1]) != list(joints):
        return None
    s = ctx.session
    e = s.joint_map.joints[jname]
    vkc_rows = rows.copy()
    vkc_rows[:, -1] = e.sign * rows[:, -1] + e.offset
    vkc_names = list(names[:-1]) + [jname]
    cur = s.vkc.q
    q_now = np.array([cur[n] for n in vkc_names])
    off = float(np.max(np.abs(vkc_rows[0] - q_now)))
    if off > 2e-3 or abs(vkc_rows[-1, -1] - goal_vkc) > 1e-6:
        return None
    if off > 1e-9:  # the reach stopped within its goal tolerance (trajopt: 1e-3) of the path's
        # start: begin at the state reached; the short first segment is checked with the rest
        vkc_rows = np.vstack([q_now, vkc_rows])
    return checked_on_chain(ctx, vkc_rows, vkc_names)


def checked_on_chain(ctx: ActionContext, vkc_rows: np.ndarray, vkc_names: list[str]):
    """``vkc_rows`` re-checked on the attached chain: collision-free motion between rows and the
    object's base held within the continuation's grasp tolerances; None if not."""
    s = ctx.session
    body = s.body
    tip = s.vkc.tip_link
    tip_pose = s.world.link_pose(body, tip)
    saved = s.world.get_q(body)
    try:
        for a, b in zip(vkc_rows[:-1], vkc_rows[1:]):
            if not s.world.check_motion(body, vkc_names, a, b):
                return None
        pe, re = closure_errors(s.world, body, vkc_names, vkc_rows, tip, tip_pose)
    finally:
        s.world.set_q(body, saved)
    tol = ctx.options.continuation
    if pe > tol.grasp_pos_tol or re > tol.grasp_rot_tol:
        return None
    return vkc_rows, vkc_names, (pe, re), tip, tip_pose


def continuation_options(ctx: ActionContext):
    """The continuation options with the base's motion cost (``base_weight``) and, unless given,
    alternative weightings (base 20 times dearer, 10 times cheaper) for recovery."""
    s = ctx.session
    opt = ctx.options.continuation
    w = dict(opt.weights)
    for n in s.base_joints:
        w.setdefault(n, ctx.options.base_weight)
    alt = opt.alt_weights or tuple(
        {**w, **{n: k * ctx.options.base_weight for n in s.base_joints}} for k in (20.0, 0.1))
    return replace(opt, weights=w, alt_weights=alt)
