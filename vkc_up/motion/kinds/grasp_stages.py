"""Grasps in stages, as manipulation stacks run them (MoveIt Task Constructor's pick and place).

A **pick** of a rigid object or tool is: a free motion to a *pre-grasp* configuration, the TCP
``approach`` metres back from the grasp along the hand's approach axis; a straight-line approach
to the grasp; the fingers close and the object is attached (the chain is rebuilt). A **place** is:
a straight *lift* of the held object (world up); a free motion to a *pre-place* configuration
``lower`` metres above the place; a straight-line lowering; the fingers open and the object is
detached; a straight *retreat* of the TCP ``retreat`` metres back along the approach axis.

The straight lines are chains of verified IK solutions ``step`` metres apart, each seeded at the
one before, over the action's joints (the whole body in the VKC encoding, the base five times as
dear as an arm joint; the arm alone in the conventional one), and every joint-space segment between
them is collision-checked; they are built backwards from the grasp (and from the place) so the free
motion ends exactly where the straight line starts. A line cut short by the IK or a collision is
kept when it covers at least :data:`MIN_LINE_FRACTION` of its distance. The pick's approach alone
may be shorter still, down to one step, when no grasp configuration has a longer one that starts
clear of the object: a top-down grasp near the edge of the arm's reach (a cube just inside a
table's edge, the base kept off the table) leaves the arm no room to rise the whole distance,
since the top-down reach shrinks as the hand rises (by about as much), and a shorter approach
from a clear pre-grasp still keeps the hand off the object in the free motion. A full-length
approach is taken whenever a grasp configuration has one.

Allowed contacts (:meth:`~vkc_up.motion.session.MotionSession.allow_grasp`): only the hand's
contact links and the object's attach group, and only from the pre-grasp to the release and during
the retreat; the free motion to the pre-grasp is planned with no allowance (the hand must clear the
object), and after the retreat the allowance is dropped, so the next action starts with the hand
checked against the object it just released. Each is a stage of :func:`~vkc_up.motion.kinds.stages.run_stages` (``pre-grasp``, ``approach``;
``lift``, ``transfer``, ``lower``, ``retreat``): the execution world times and replays each on the
chain it was planned on, allowing the grasp only in the stages whose chain holds the object or that
end with it held, and dropping the allowance after the ``retreat`` (``ends_grasp``).

The free motions are the context's strategy's (:meth:`~vkc_up.motion.kinds.context.ActionContext.plan_to`),
so both motion back-ends and both encodings run the same stages.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping, Sequence

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds.closed_chain import near_ik
from vkc_up.motion.kinds.stages import Stage, run_stages
from vkc_up.motion.kinds.ik_goals import IKGoals
from vkc_up.motion.results import ActionResult, ActionTimes, FailureCause, SearchFacts, StraightLines
from vkc_up.motion.world import describe_contacts

#: Largest joint change (rad / m) between two neighbouring straight-line states: more means the IK
#: jumped to another branch and the "straight line" would not be one.
MAX_STEP_JUMP = 0.35
#: The shortest part of a stage's distance a straight line may cover and still count.
MIN_LINE_FRACTION = 0.5


@dataclass(frozen=True)
class GraspStageOptions:
    """Distances of the grasp stages (m); 0 turns a stage off.

    Attributes:
        approach: pre-grasp distance back along the approach axis.
        lift: straight lift of the held object before the free motion of a place.
        lower: pre-place height above the place.
        retreat: straight retreat along the approach axis after the release.
        step: spacing of the straight lines' IK states.
        ik_budget: evaluations per straight-line IK state.
    """

    approach: float = 0.08
    lift: float = 0.05
    lower: float = 0.05
    retreat: float = 0.08
    step: float = 0.01
    ik_budget: int = 1_500


#: The distances a task gets when it names none.
DEFAULT_STAGES = GraspStageOptions()


def stage_options(task) -> GraspStageOptions:
    """The task's grasp-stage distances: its ``grasp_stages`` (approach, lift, lower, retreat; the
    task file's key of that name) over the defaults."""
    return replace(DEFAULT_STAGES, **dict(task.grasp_stages))


def approach_axis(session) -> np.ndarray:
    """The hand's approach direction in the world at the session's current configuration."""
    robot = session.robot
    _, quat = session.world.link_pose(session.body, session.ee_link)
    R_ee = se3.pose_to_matrix((0.0, 0.0, 0.0), quat)[:3, :3]
    a = R_ee @ robot.tool.tcp[:3, :3] @ np.asarray(robot.tool.approach, dtype=float)
    return a / np.linalg.norm(a)


def straight_line(ctx, joints: Sequence[str], link: str, displacement: Sequence[float],
                  opts: GraspStageOptions, min_fraction: float = MIN_LINE_FRACTION) -> np.ndarray | None:
    """Rows over ``joints`` that move ``link`` from where it is now by the world ``displacement``
    (or at least ``min_fraction`` of it) with its orientation kept, collision-checked; None if no
    such line exists. The world is left at the start configuration."""
    s = ctx.session
    w, b = s.world, s.body
    joints = list(joints)
    d = np.asarray(displacement, dtype=float)
    dist = float(np.linalg.norm(d))
    start = w.get_q(b)
    q = w.get_q(b, joints)
    rows = [np.array([q[n] for n in joints])]
    if dist <= 0.0:
        return np.array(rows)
    pos, quat = w.link_pose(b, link)
    n = max(1, int(np.ceil(dist / opts.step)))
    try:
        for k in range(1, n + 1):
            w.set_q(b, start)
            target = IKTarget(link, tuple(np.asarray(pos) + d * (k / n)), tuple(quat))
            q_next = near_ik(ctx, {**start, **q}, target, budget=opts.ik_budget, spread=0.2,
                             joints=joints, n_solutions=1)
            row = None if q_next is None else np.array([q_next[n_] for n_ in joints])
            w.set_q(b, start)
            if row is None or np.max(np.abs(row - rows[-1])) > MAX_STEP_JUMP or \
                    not w.check_motion(b, joints, rows[-1], row):
                break
            rows.append(row)
            q = dict(zip(joints, row))
    finally:
        w.set_q(b, start)
    return np.array(rows) if len(rows) - 1 >= max(1e-9, min_fraction * n) else None


def backed_out(ctx, joints: Sequence[str], goals: Sequence[Mapping[str, float]], link: str,
               displacement, opts: GraspStageOptions, arm: Sequence[str],
               min_fraction: float = MIN_LINE_FRACTION):
    """For each goal the straight line from the displaced pose (at least ``min_fraction`` of the
    way) into it: ``[(pre_goal, rows)]`` (``rows`` over ``arm``, ending at the goal), for the goals
    that have one, in their order."""
    s = ctx.session
    w, b = s.world, s.body
    saved = w.get_q(b)
    out = []
    try:
        for g in goals:
            w.set_q(b, {**saved, **g})
            d = displacement() if callable(displacement) else displacement
            rows = straight_line(ctx, arm, link, d, opts, min_fraction)
            if rows is None:
                continue
            pre = {**dict(g), **dict(zip(arm, rows[-1]))}
            out.append(({n: pre[n] for n in joints}, rows[::-1]))
    finally:
        w.set_q(b, saved)
    return out


def full_rows(session, names: Sequence[str], rows: np.ndarray) -> np.ndarray:
    """``rows`` over ``names`` as rows over every VKC joint (the others at their current values)."""
    q = session.vkc.q
    full_names = session.vkc.joint_names
    out = np.empty((len(rows), len(full_names)))
    for i, n in enumerate(full_names):
        out[:, i] = rows[:, list(names).index(n)] if n in names else q[n]
    return out


def joined(*parts: np.ndarray) -> np.ndarray:
    """Paths one after the other, each part's first row dropped where it repeats the last one."""
    out = [parts[0]]
    for p in parts[1:]:
        if len(p) and np.allclose(p[0], out[-1][-1], atol=1e-12):
            p = p[1:]
        out.append(p)
    return np.vstack(out)


def _contacts(session, q: Mapping[str, float]) -> list:
    """The contacts at the configuration ``q`` (some VKC joints) under the current rules."""
    w, b = session.world, session.body
    saved = w.get_q(b)
    try:
        w.set_q(b, {**saved, **q})
        return w.contacts()
    finally:
        w.set_q(b, saved)


def _stage(ctx, label: str, kind: str, joints: Sequence[str], rows: np.ndarray, t0, **facts) -> ActionResult:
    """A stage's result over ``rows`` (over ``joints``); the session is left at its last row."""
    s = ctx.session
    out = ctx.result(label, kind, joints, rows, t0, **facts)
    s.set_q(dict(zip(joints, rows[-1])))
    out.state_after = s.state()
    return out


@dataclass
class _Chosen:
    """What a free-motion stage hands to the straight stage after it: the straight rows (over the
    action's joints) from where the free motion ended, and the grasp candidate taken."""

    rows: np.ndarray | None = None
    grasp: int = 0


def _pre_grasp_of(ctx, label: str, kind: str, obj, t0, joints, whole_body: bool, acm_before):
    """For one grasp of ``obj``: ``(pre-grasps [(q, approach rows)], IK goals, reason)``; the grasp
    allowance in force while the IK and the straight lines are solved, the pre-grasps clear without it."""
    s = ctx.session
    opts = stage_options(s.task)
    xyz, quat = ctx.grasp_target(obj)
    saved = s.allow_grasp(obj.name)
    try:
        ik = ctx.ik_search(joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                           seed_bounds=ctx.base_seed_bounds(xyz) if whole_body else None)
        if not ik.goals:
            return [], ik, f"no IK for the grasp at ({xyz[0]:.2f}, {xyz[1]:.2f}, {xyz[2]:.2f}): {ik.reason}"
        pre = backed_out(ctx, joints, ik.goals, s.ee_link, lambda: -approach_axis(s) * opts.approach, opts,
                         list(joints), min_fraction=min(1.0, opts.step / opts.approach) if opts.approach > 0 else 1.0)
    finally:
        s.restore_acm(saved)
    s.restore_acm(acm_before.copy())
    hits = [_contacts(s, p) for p, _ in pre]
    clear = [pr for pr, h in zip(pre, hits) if not h]
    full = [pr for pr in clear if len(pr[1]) - 1 >= MIN_LINE_FRACTION * np.ceil(opts.approach / opts.step)]
    clear = full or clear  # a short approach only where no grasp configuration has a long one
    why = "" if clear else (f"no clear straight approach of {opts.approach:g} m to any of {len(ik.goals)} "
                            "grasp configurations (" + (f"the pre-grasp touches: {describe_contacts(hits[0])}"
                                                        if pre else "no straight line out of the grasp") + ")")
    return clear, ik, why


def _free_to_pre_grasp(ctx, label: str, kind: str, obj, t0, joints, whole_body: bool, acm_before,
                       chosen: _Chosen) -> ActionResult:
    """The ``pre-grasp`` stage: over the grasp candidates in order, a free motion (no grasp
    allowance) to a pre-grasp of the first that has one; the scene unchanged on failure."""
    from vkc_up.motion.grasp_candidates import grasp_candidates, with_grasp

    s = ctx.session
    reasons, ik_time, last = [], 0.0, IKGoals([])
    for k, g in enumerate(grasp_candidates(s, obj)):
        pre, ik, why = _pre_grasp_of(ctx, label, kind, with_grasp(obj, g), t0, joints, whole_body, acm_before)
        ik_time, last = ik_time + ik.time_s, ik  # the last grasp's seeds and IK
        if pre:
            goals = [p for p, _ in pre]
            res = ctx.plan_to(joints, goals, t0, ctx.base_bounds(s.vkc.q, goals) if whole_body else None,
                              target=ik.query)
            if res.success:
                chosen.rows, chosen.grasp = pre[res.goal_index][1], k
                return _stage(ctx, label, kind, joints, res.path, t0,
                              times=ActionTimes(ik_s=ik_time, path_s=res.time_s),
                              search=SearchFacts(grasp=k, ik_goals=len(ik.goals), states_checked=res.states_checked),
                              ik=ik.ik, seeding=ik.seeding)
            why = res.reason
        reasons.append(f"grasp {k + 1}: {why}")
        if ctx.left(t0) <= 0:
            break
    cause = FailureCause.IK_UNREACHABLE if all("no IK" in r for r in reasons) else FailureCause.PATH_NOT_FOUND
    return ctx.fail(label, kind, f"{obj.name!r}: " + "; ".join(r[:240] for r in reasons), t0, cause=cause,
                    strict=False, times=ActionTimes(ik_s=ik_time), ik=last.ik, seeding=last.seeding)


def pick_in_stages(ctx, label: str, kind: str, obj, t0, joints: Sequence[str], *, whole_body: bool) -> ActionResult:
    """The staged pick of the rigid ``obj`` (or tool) by the hand: ``pre-grasp`` (a free motion, no
    grasp allowance), ``approach`` (the straight line in, the allowance in force; then attached).
    On failure the scene and the allowed collisions are as they were."""
    s = ctx.session
    joints = list(joints)
    opts = stage_options(s.task)
    acm_before = s.world.acm.copy()
    chosen = _Chosen()

    def approach(c, _t):
        s.allow_grasp(obj.name)
        n = max(1, int(np.ceil(opts.approach / opts.step)))  # straight_line's steps over the whole distance
        out = _stage(c, label, kind, joints, chosen.rows, t0,
                     lines=StraightLines(approach_waypoints=len(chosen.rows),
                                         approach_m=round(opts.approach * (len(chosen.rows) - 1) / n, 4)))
        s.attach(obj.name)
        out.state_after = s.state()
        return out

    out = run_stages(ctx, label, kind, [
        Stage("pre-grasp", lambda c, _t: _free_to_pre_grasp(c, label, kind, obj, t0, joints, whole_body,
                                                            acm_before, chosen)),
        Stage("approach", approach)], t0)
    if not out.success:
        s.restore_acm(acm_before)
    return out


def _transfer(ctx, label: str, kind: str, what: str, target: IKTarget, t0, joints, whole_body: bool,
              seed_bounds, chosen: _Chosen) -> ActionResult:
    """The ``transfer`` stage: place IK, a pre-place above each goal, a free motion to one."""
    s = ctx.session
    opts = stage_options(s.task)
    ik = ctx.ik_search(joints, target, t0, seed_bounds=seed_bounds)
    if not ik.goals:
        return ctx.fail(label, kind, f"no IK to put {what}: {ik.reason}", t0, cause=FailureCause.IK_UNREACHABLE,
                        strict=False, times=ActionTimes(ik_s=ik.time_s), ik=ik.ik, seeding=ik.seeding)
    pre = backed_out(ctx, joints, ik.goals, s.vkc.tip_link, (0.0, 0.0, opts.lower), opts, list(joints))
    if not pre:
        return ctx.fail(label, kind, f"no straight lowering of {opts.lower:g} m into any of {len(ik.goals)} "
                        "place goals", t0, strict=False, times=ActionTimes(ik_s=ik.time_s))
    goals = [p for p, _ in pre]
    res = ctx.plan_to(joints, goals, t0, ctx.base_bounds(s.vkc.q, goals) if whole_body else None,
                      target=ik.query)
    if not res.success:
        return ctx.path_failure(label, kind, res, t0, strict=False, times=ActionTimes(ik_s=ik.time_s))
    chosen.rows = pre[res.goal_index][1]
    return _stage(ctx, label, kind, joints, res.path, t0, times=ActionTimes(ik_s=ik.time_s, path_s=res.time_s))


def _retreat(ctx, label: str, kind: str, name: str, joints, t0) -> ActionResult:
    """The ``retreat`` stage after the release of ``name``: the straight line back along the
    approach axis with the grasp allowance, then the allowance dropped; the end must be clear."""
    s = ctx.session
    opts = stage_options(s.task)
    rows = straight_line(ctx, joints, s.ee_link, -approach_axis(s) * opts.retreat, opts)
    if rows is None:
        return ctx.fail(label, kind, f"no straight retreat of {opts.retreat:g} m from {name!r}", t0,
                        strict=False)
    saved, q0 = s.world.acm.copy(), s.vkc.q
    s.set_q(dict(zip(joints, rows[-1])))
    s.world.acm.remove_reason("grasp")  # the next action checks the hand against the object
    s.world.refresh()
    hits = s.world.contacts()
    if hits:
        s.restore_acm(saved)
        s.set_q(q0)
        return ctx.fail(label, kind, f"the retreat from {name!r} ends in contact: {describe_contacts(hits)}", t0,
                        cause=FailureCause.GOAL_IN_COLLISION, strict=False)
    s.set_q(q0)
    out = _stage(ctx, label, kind, joints, rows, t0)
    out.ends_grasp = True
    return out


def place_in_stages(ctx, label: str, kind: str, obj, place_name: str, target: IKTarget, t0,
                    joints: Sequence[str], *, whole_body: bool, seed_bounds=None) -> ActionResult:
    """The staged place of ``obj``, held by the hand, at ``target`` (its root's pose): ``lift``,
    ``transfer``, ``lower`` (then released: detached), ``retreat``. On failure the scene is as it was."""
    s = ctx.session
    opts = stage_options(s.task)
    joints = list(joints)
    chosen = _Chosen()
    stages = []
    lift = straight_line(ctx, joints, s.vkc.tip_link, (0.0, 0.0, opts.lift), opts) if opts.lift > 0 else None
    if lift is not None and len(lift) > 1:  # no room above (a shelf): the transfer starts where it stands
        stages.append(Stage("lift", lambda c, _t: _stage(c, label, kind, joints, lift, t0)))
    what = f"{obj.name!r} at {place_name!r}"
    stages.append(Stage("transfer", lambda c, _t: _transfer(c, label, kind, what, target, t0, joints,
                                                            whole_body, seed_bounds, chosen)))

    def lower(c, _t):
        out = _stage(c, label, kind, joints, chosen.rows, t0, lines=StraightLines(lower_waypoints=len(chosen.rows)))
        s.detach(obj.name)  # the fingers open
        out.state_after = s.state()
        return out

    stages.append(Stage("lower", lower))
    if opts.retreat > 0:
        stages.append(Stage("retreat", lambda c, _t: _retreat(c, label, kind, obj.name, joints, t0)))
    return run_stages(ctx, label, kind, stages, t0)
