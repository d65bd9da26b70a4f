"""The conventional encoding's base poses: ``base_<state>`` sampled with the same IK the VKC uses.

The non-VKC baseline (kinds ``move``, ``pick``, ``place``, ``open``, ``close``) drives the base
(x, y, theta; arm frozen) to a base pose from which the arm can reach, then plans the **arm alone
with the base fixed**. The base pose of a symbol ``base_<state>`` is *sampled with the same IK* the
VKC uses (whole-body IK to the grasp of the object in ``<state>``, collision-free): for an
articulated object the sampled pose must also let the arm alone reach the grasp at every other
named state of the object (the conventional ``open(o, s1, s2, b)`` operates from the base of
``s1``), for a rigid object's place it must reach the place pose (just above the object lying
there, if another one does: the plan then only drives through). The same IK, path planner and
continuation run underneath, so the comparison isolates the VKC idea: the base pose comes from the
same whole-body IK, only the planning of base and arm is split.

The sampled poses, with the arm paths verified from each, are handed on in the run's
:class:`~vkc_up.motion.kinds.handoff.BaselineState`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

from vkc_up.errors import MotionError
from vkc_up.motion.budget import MIN_SEARCH
from vkc_up.motion.grasp_candidates import grasp_candidates, with_grasp
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.handoff import ArmPlan
from vkc_up.motion.kinds.ik_goals import IKGoals

#: Gap (m) between a held object and an object lying at the place whose base pose is sampled.
PASS_CLEARANCE = 0.05


def state_of_base_symbol(ctx, label: str, symbol: str):
    """``base_<state>`` -> (object spec or None, state symbol)."""
    s = ctx.session
    if not symbol.startswith("base_"):
        raise MotionError(f"{label}: {symbol!r} is not a base symbol (base_<state>)")
    state = symbol[len("base_"):]
    for o in s.task.objects:
        if o.kind == "articulated" and state.startswith(o.name + "_"):
            ctx.local_state(label, o, state)
            return o, state
    try:
        s.task.place(state)
    except Exception:
        raise MotionError(f"{label}: base symbol {symbol!r} names no state of the task") from None
    return None, state


def _arm_operates(ctx, obj, values: Sequence[float], store: dict):
    """An IK acceptance test: from the candidate's base, the arm alone (base fixed) can move the
    object from its current value to each of ``values`` with the chain closed (arm-only
    continuation with the object not attached); the arm plans are kept in ``store``."""
    from vkc_up.kinematics import se3
    from vkc_up.motion.articulated import follow_handle

    s = ctx.session
    ob = s.world.body(obj.name)
    grasp = se3.pose_to_matrix(obj.grasp.pose.xyz, obj.grasp.pose.quat)

    def accept(q: dict[str, float]) -> bool:
        saved = s.world.get_q(s.body)
        try:
            # the base must be reachable by ``move``: free there with the arm as it is now
            s.world.set_q(s.body, {n: q[n] for n in s.base_joints})
            if s.world.in_collision():
                return False
            s.world.set_q(s.body, q)
            paths = []
            for v in values:
                opt = replace(ctx.options.continuation,
                              max_evaluations=max(MIN_SEARCH, int(ctx.options.budget.evaluations * 0.15)))
                res = follow_handle(s.world, s.body, s.arm_joints, ob, obj.joint, v, s.ee_link,
                                    obj.grasp.link, grasp, rng=ctx.rng, options=opt)
                if not res.success:
                    return False
                paths.append((v, res.path, list(res.joint_names)))
            store[base_key(q, s.base_joints)] = ArmPlan(dict(q), tuple(paths))
            return True
        finally:
            s.world.set_q(s.body, saved)

    return accept


def base_key(q, names) -> tuple:
    """The base values of ``q`` (rounded to 1e-6) as a dictionary key."""
    return tuple(round(float(q[n]), 6) for n in names)


def _object_at(s, place):
    """The rigid object lying at ``place`` (its grasp link within 0.3 m, L1 in x and y), or None."""
    for o in s.task.objects:
        if o.kind != "articulated" and o.name in s.world.bodies and o.grasp is not None:
            pos, _ = s.world.link_pose(o.name, o.grasp.link)
            if abs(pos[0] - place.pose.xyz[0]) + abs(pos[1] - place.pose.xyz[1]) < 0.3:
                return o
    return None


def _hold_over(s, place, lying):
    """Where the held object's root goes when the base pose of ``place`` is sampled: the place
    pose, or, with ``lying`` (another object) on it, that pose raised by the lying object's height
    and :data:`PASS_CLEARANCE`.

    A plan may drive through a place's base pose while holding an object (a ``move`` on to another
    place follows); the held object cannot be put where another one lies, so every IK solution at
    the place pose itself collides. Held just above the lying one, it needs the same reach over
    the place, and the pose is free. Both objects rest on the place's support, so the lying one's
    height is how far the held one's bottom must rise."""
    if lying is None:
        return place.pose.xyz
    lo, hi = s.world.aabb(lying.name)
    x, y, z = place.pose.xyz
    return (x, y, z + float(hi[2] - lo[2]) + PASS_CLEARANCE)


def sample_base(ctx, label: str, symbol: str, t0) -> IKGoals:
    """Sample the base pose of ``base_<state>``: whole-body goal configurations."""
    from vkc_up.kinematics import se3

    s = ctx.session
    obj, state = state_of_base_symbol(ctx, label, symbol)
    baseline = ctx.handoff.baseline
    pre = baseline.presampled.get(symbol)
    if pre:
        baseline.base_plans = {base_key(p.grasp, s.base_joints): p for p in pre}
        return IKGoals([dict(p.grasp) for p in pre])
    if obj is None:
        place = s.task.place(state)
        lying = _object_at(s, place)
        if s.vkc.attached:
            target = IKTarget(s.vkc.tip_link, _hold_over(s, place, lying), place.pose.quat,
                              free_axis=(0, 0, 1) if "yaw" in place.free_axes else None)
            return ctx.ik_search(s.robot_joints, target, t0,
                                 seed_bounds=ctx.base_seed_bounds(target.position))
        # an object lying at the place: reach its grasp
        if lying is None:
            raise MotionError(f"{label}: nothing to reach at {state!r}")
        xyz, quat = ctx.grasp_target(with_grasp(lying, grasp_candidates(s, lying)[0]))  # the pick's first
        acm_saved = s.allow_grasp(lying.name)  # the grasp's contacts, as the pick allows them
        try:
            return ctx.ik_search(s.robot_joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                                 seed_bounds=ctx.base_seed_bounds(xyz))
        finally:
            s.restore_acm(acm_saved)
    st = ctx.local_state(label, obj, state)
    # grasp poses of the handle at each named state (object not attached: its own tree's FK)
    tree = s.vkc.object_tree(obj.name)
    base_T = s.vkc.object_pose(obj.name)
    grasp_T = se3.pose_to_matrix(obj.grasp.pose.xyz, obj.grasp.pose.quat)
    q0 = s.vkc.object_joint_values(obj.name)
    targets = {}
    for other in obj.states:
        T = tree.fk({**q0, obj.joint: other.value}, base_T)[obj.grasp.link] @ grasp_T
        xyz, quat = se3.matrix_to_pose(T)
        targets[other.name] = IKTarget(s.ee_link, xyz, quat)
    main = targets[st.name]
    values = [o.value for o in obj.states if o.name != st.name]
    acm_saved = s.allow_grasp(obj.name)
    store: dict = {}
    try:
        out = ctx.ik_search(s.robot_joints, main, t0, seed_bounds=ctx.base_seed_bounds(main.position),
                            accept=_arm_operates(ctx, obj, values, store) if values else None)
        baseline.base_plans = dict(store)
        return out
    finally:
        s.restore_acm(acm_saved)


def presample_bases(runner, symbol: str, budget: int = 360_000, n: int = 8,
                    samplings: int | None = None) -> list[ArmPlan]:
    """Pre-sample base poses for ``base_<state>`` as the conventional encoding assumes (offline).

    Each sampling runs with the whole phase on IK (``ik_share`` 1) for one goal at a time, in
    phases of at most 120,000 evaluations of IK, until ``budget`` evaluations are spent, ``n``
    poses are found or ``samplings`` samplings ran (None: no limit).

    Returns up to ``n`` :class:`~vkc_up.motion.kinds.handoff.ArmPlan` entries; put them in
    ``runner.handoff.baseline.presampled[symbol]`` of the runners that should use them (the
    ``move`` then drives to one of them and the arm reaches and operates from there).
    """
    base_opts = replace(runner.options, ik_share=1.0, ik_solutions=1)
    s = runner.session
    out: dict = {}
    t0 = runner.context().start()
    done = 0
    while len(out) < n and (samplings is None or done < samplings):
        left = budget - t0.spent()
        if left < 6_000:
            break
        done += 1
        phase = replace(base_opts.budget, evaluations=int(min(left, 120_000) / 0.6))
        ctx = runner.context(replace(base_opts, budget=phase))
        goals = sample_base(ctx, symbol, symbol, ctx.start()).goals
        plans = runner.handoff.baseline.base_plans
        for g in goals:
            k = base_key(g, s.base_joints)
            if k in plans:
                out[k] = plans[k]
    return list(out.values())
