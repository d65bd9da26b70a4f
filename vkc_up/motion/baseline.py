"""The non-VKC baseline: the conventional encoding's actions, base and arm planned apart.

``move(b1, b2)`` drives the base (x, y, theta; arm frozen) to a base pose from which the arm can
reach; ``pick`` / ``place`` / ``open`` / ``close`` then plan the **arm alone with the base fixed**.
The base pose of a symbol ``base_<state>`` is *sampled with the same IK* the VKC uses (whole-body IK
to the grasp of the object in ``<state>``, collision-free): for an articulated object the sampled
pose must also let the arm alone reach the grasp at every other named state of the object (the
conventional ``open(o, s1, s2, b)`` operates from the base of ``s1``), for a rigid object's place it
must reach the place pose (just above the object lying there, if another one does: the plan then
only drives through). The same IK, RRT-Connect and continuation run underneath, so the
comparison isolates the VKC idea: the base pose comes from the same whole-body IK, only the
planning of base and arm is split.

The handlers keep what one action hands to the next in the runner's
:class:`BaselineState` (``runner.baseline``): the base poses sampled for a ``move`` with the arm
paths verified from each, and the one the ``move`` reached, which the ``open`` / ``close`` after it
uses.
"""

from __future__ import annotations


from dataclasses import dataclass, field, replace
from typing import Sequence

from vkc_up.errors import MotionError
from vkc_up.motion.budget import MIN_SEARCH
from vkc_up.motion.grasp_candidates import grasp_candidates, with_grasp
from vkc_up.motion.grasp_stages import pick_in_stages, release_and_retreat, staged_place
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.registry import HandlerRegistry, check_arity, held_object, task_place
from vkc_up.motion.results import ActionResult


#: Gap (m) between a held object and an object lying at the place whose base pose is sampled.
PASS_CLEARANCE = 0.05


@dataclass
class BaselineState:
    """What the conventional actions of one runner hand on.

    Attributes:
        presampled: ``base_<state>`` symbol -> pre-sampled entries ``(whole-body grasp
            configuration, arm paths)`` (:func:`presample_bases`); a ``move`` to that symbol drives to
            one of them instead of sampling.
        base_plans: base key (:func:`base_key`) -> ``(configuration, arm paths)`` of the base poses
            the last sampling returned.
        arm_plan: the entry of the base pose the last ``move`` reached (None if none, or once used).
    """

    presampled: dict[str, list] = field(default_factory=dict)
    base_plans: dict[tuple, tuple] = field(default_factory=dict)
    arm_plan: tuple | None = None


def register(registry: HandlerRegistry) -> None:
    """Add the conventional actions' handlers to ``registry``."""
    registry.register("move", move)
    registry.register("pick", pick)
    registry.register("place", place)
    registry.register("open", operate)
    registry.register("close", operate)


def _state_of_base_symbol(runner, label: str, symbol: str):
    """``base_<state>`` -> (object spec or None, state symbol)."""
    s = runner.session
    if not symbol.startswith("base_"):
        raise MotionError(f"{label}: {symbol!r} is not a base symbol (base_<state>)")
    state = symbol[len("base_"):]
    for o in s.task.objects:
        if o.kind == "articulated" and state.startswith(o.name + "_"):
            runner.local_state(label, o, state)
            return o, state
    try:
        s.task.place(state)
    except Exception:
        raise MotionError(f"{label}: base symbol {symbol!r} names no state of the task") from None
    return None, state


def _arm_operates(runner, obj, values: Sequence[float], store: dict):
    """An IK acceptance test: from the candidate's base, the arm alone (base fixed) can move the
    object from its current value to each of ``values`` with the chain closed (arm-only
    continuation with the object not attached); the arm paths are kept in ``store``."""
    from vkc_up.kinematics import se3
    from vkc_up.motion.articulated import follow_handle

    s = runner.session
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
                opt = replace(runner.options.continuation,
                              max_evaluations=max(MIN_SEARCH, int(runner.options.budget.evaluations * 0.15)))
                res = follow_handle(s.world, s.body, s.arm_joints, ob, obj.joint, v, s.ee_link,
                                    obj.grasp.link, grasp, rng=runner.rng, options=opt)
                if not res.success:
                    return False
                paths.append((v, res.path, list(res.joint_names)))
            store[base_key(q, s.base_joints)] = (dict(q), paths)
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


def sample_base(runner, label: str, symbol: str, t0):
    """Sample the base pose of ``base_<state>``; returns (goal configs, reason, IK time)."""
    from vkc_up.kinematics import se3

    s = runner.session
    obj, state = _state_of_base_symbol(runner, label, symbol)
    pre = runner.baseline.presampled.get(symbol)
    if pre:
        runner.baseline.base_plans = {base_key(q, s.base_joints): (q, paths) for q, paths in pre}
        return [dict(q) for q, _ in pre], "", 0.0
    if obj is None:
        place = s.task.place(state)
        lying = _object_at(s, place)
        if s.vkc.attached:
            target = IKTarget(s.vkc.tip_link, _hold_over(s, place, lying), place.pose.quat,
                              free_axis=(0, 0, 1) if "yaw" in place.free_axes else None)
            return runner.ik_goals(s.robot_joints, target, t0,
                                   seed_bounds=runner.base_seed_bounds(target.position))
        # an object lying at the place: reach its grasp
        if lying is None:
            raise MotionError(f"{label}: nothing to reach at {state!r}")
        obj = with_grasp(lying, grasp_candidates(s, lying)[0])  # the grasp the pick tries first
        xyz, quat = runner.grasp_target(obj)
        acm_saved = s.allow_grasp(obj.name)  # the grasp's contacts, as the pick will allow them
        try:
            return runner.ik_goals(s.robot_joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                                   seed_bounds=runner.base_seed_bounds(xyz))
        finally:
            s.restore_acm(acm_saved)
    st = runner.local_state(label, obj, state)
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
        goals, why, t = runner.ik_goals(s.robot_joints, main, t0,
                                        seed_bounds=runner.base_seed_bounds(main.position),
                                        accept=_arm_operates(runner, obj, values, store)
                                        if values else None)
        runner.baseline.base_plans = dict(store)
        return goals, why, t
    finally:
        s.restore_acm(acm_saved)


def move(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``(move b1 b2)``: the base alone (arm as it is) to a base pose sampled for ``b2``."""
    t0 = runner.start()
    check_arity(label, args, 2, "(move b1 b2)")
    s = runner.session
    if any(s.object_spec(o).kind == "articulated" for o in s.vkc.attached):
        raise MotionError(f"{label}: the robot holds an articulated object; it cannot drive")
    goals, why, t_ik = sample_base(runner, label, args[1], t0)
    if not goals:
        return runner.fail(label, "move-base", f"no base pose reaches {args[1]!r}: {why}", t0,
                           ik_time_s=t_ik)
    base = s.base_joints
    cur = s.vkc.q
    base_goals = [{**{n: g[n] for n in base}} for g in goals]
    # the arm stays as it is while the base drives; the goal base must be free with it
    res = runner.plan_to(base, base_goals, t0, runner.base_bounds(cur, base_goals))
    if not res.success:
        return runner.fail(label, "move-base", res.reason, t0, ik_time_s=t_ik)
    out = runner.result(label, "move-base", base, res.path, t0, ik_time_s=t_ik,
                        rrt_time_s=res.time_s)
    s.set_q(dict(zip(base, res.path[-1])))
    # the arm grasp and arm-only opening path verified for the base pose reached
    runner.baseline.arm_plan = runner.baseline.base_plans.get(base_key(s.vkc.q, s.base_joints))
    out.state_after = s.state()
    return out


def pick(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``(pick o s b)``: the arm alone reaches the grasp of the rigid ``o``; attaches it."""
    t0 = runner.start()
    check_arity(label, args, 3, "(pick o s b)")
    s = runner.session
    obj = s.object_spec(args[0], label)
    if obj.kind == "articulated":
        raise MotionError(f"{label}: {obj.name!r} is articulated; the conventional domain opens "
                          "and closes it")
    if obj.name in s.vkc.attached:
        raise MotionError(f"{label}: object {obj.name!r} is already held")
    acm_saved = s.allow_grasp(obj.name)
    out = pick_in_stages(runner, label, "arm-pick", obj, t0, s.arm_joints, whole_body=False,
                      acm_before=acm_saved)  # approach, grasp (grasp_stages)
    if not out.success:
        s.restore_acm(acm_saved)
        return out
    s.attach(obj.name)
    out.state_after = s.state()
    return out


def place(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``(place o s b)``: the arm alone puts the held ``o`` at the place pose; detaches it."""
    t0 = runner.start()
    check_arity(label, args, 3, "(place o s b)")
    s = runner.session
    obj = held_object(s, label, args[0])
    place = task_place(s, label, args[1])
    target = IKTarget(s.vkc.tip_link, place.pose.xyz, place.pose.quat,
                      free_axis=(0, 0, 1) if "yaw" in place.free_axes else None)
    # lift, lower, release, retreat (grasp_stages)
    out = staged_place(runner, label, "arm-place", target, t0, s.arm_joints, whole_body=False)
    if not out.success:
        out.reason = f"arm place of {obj.name!r} at {args[1]!r} from this base: {out.reason}"
        return out
    return release_and_retreat(runner, label, obj.name, out, t0, s.arm_joints)


def reach_handle(runner, label: str, obj, t0) -> ActionResult:
    """Arm-only reach of an articulated object's handle from the current base; attaches it."""
    s = runner.session
    acm_saved = s.allow_grasp(obj.name)
    goals = None
    plan = runner.baseline.arm_plan
    if plan is not None:
        q_grasp, paths = plan
        goals = [{n: q_grasp[n] for n in s.arm_joints}]
        if paths:
            v, rows, names = paths[0]
            runner.planned_paths[obj.name] = (rows, names)
    runner.baseline.arm_plan = None
    out = runner.reach(label, "arm-reach", obj, t0, s.arm_joints, whole_body=False, goals=goals)
    if not out.success:
        s.restore_acm(acm_saved)
        return out
    s.attach(obj.name)
    out.state_after = s.state()
    return out


def operate_arm(runner, label: str, obj, value: float, t0) -> ActionResult:
    """Arm-only closed-chain continuation (base fixed) to the object joint ``value``; detaches."""
    s = runner.session
    out = runner.operate(label, "arm-operate", obj, value, t0, s.arm_joints)
    if out.success:
        s.detach(obj.name)
        out.state_after = s.state()
    return out


def operate(runner, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
    """``open`` / ``close(o, s1, s2, b)``: arm reach to the handle, then arm-only continuation.

    Returns one result whose ``details["phases"]`` holds the reach and the operate results.
    """
    t0 = runner.start()
    check_arity(label, args, 4, "(open|close o s1 s2 b)")
    s = runner.session
    obj = s.object_spec(args[0], label)
    if obj.kind != "articulated":
        raise MotionError(f"{label}: {obj.name!r} is not articulated")
    if s.vkc.attached:
        raise MotionError(f"{label}: the robot already holds {s.vkc.attached[-1]!r}")
    runner.local_state(label, obj, args[1])
    st2 = runner.local_state(label, obj, args[2])
    q_before = s.vkc.q
    acm_before = s.world.acm.copy()
    reach = reach_handle(runner, label, obj, t0)
    if not reach.success:
        return reach
    t1 = runner.start()
    try:
        op = operate_arm(runner, label, obj, st2.value, t1)
    except MotionError:
        s.undo_pick(obj.name, q_before, acm_before)
        raise
    if not op.success:
        s.undo_pick(obj.name, q_before, acm_before)
        return op
    op.details["phases"] = [reach.to_dict(), op.to_dict()]
    op.time_s = t0.seconds()
    op.base_cost += reach.base_cost
    op.arm_cost += reach.arm_cost
    return op


def presample_bases(runner, symbol: str, budget: int = 360_000, n: int = 8,
                    samplings: int | None = None) -> list:
    """Pre-sample base poses for ``base_<state>`` as the conventional encoding assumes (offline).

    Each sampling runs with the whole phase on IK (``ik_share`` 1) for one goal at a time, in
    phases of at most 120,000 evaluations of IK, until ``budget`` evaluations are spent, ``n``
    poses are found or ``samplings`` samplings ran (None: no limit).

    Returns up to ``n`` entries ``(whole-body grasp configuration, arm paths)``; put them in
    ``runner.baseline.presampled[symbol]`` of the runners that should use them (the ``move`` then
    drives to one of them and the arm reaches and operates from there).
    """
    base_opts = replace(runner.options, ik_share=1.0, ik_solutions=1)
    s = runner.session
    out: dict = {}
    t0 = runner.start()
    done = 0
    while len(out) < n and (samplings is None or done < samplings):
        left = budget - t0.spent()
        if left < 6_000:
            break
        done += 1
        phase = replace(base_opts.budget, evaluations=int(min(left, 120_000) / 0.6))
        with runner.using(replace(base_opts, budget=phase)):
            goals, why, _t = sample_base(runner, symbol, symbol, runner.start())
        plans = runner.baseline.base_plans
        for g in goals:
            k = base_key(g, s.base_joints)
            if k in plans:
                out[k] = plans[k]
    return list(out.values())
