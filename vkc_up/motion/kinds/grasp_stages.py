"""Grasps in stages, as manipulation stacks run them (MoveIt Task Constructor's pick and place).

A **pick** of a rigid object or tool is: a free motion to a *pre-grasp* configuration, the TCP
``approach`` metres back from the grasp along the hand's approach axis; a straight-line approach
to the grasp; the fingers close and the object is attached (the chain is rebuilt); a straight
*lift* of the held object (world up), so the action after the pick, a tool's use or a base's
move, starts with it off its support. A **place** is: a free motion to a *pre-place*
configuration ``lower`` metres above the place (after a lift when the held object rests on
something again, as a tool may after its use); a straight-line lowering; the fingers open and the
object is detached; a straight *retreat* of the TCP ``retreat`` metres back along the approach axis.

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
checked against the object it just released. Each is a stage of :func:`~vkc_up.motion.kinds.stages.run_stages` (``pre-grasp``, ``approach``,
``grasp``, ``lift``; ``transfer``, ``lower``, ``release``, ``retreat``): the execution world times and replays each on the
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
from vkc_up.motion.kinds.fingers import closing_values, finger_joints, finger_rows
from vkc_up.motion.kinds.ik_goals import IKGoals
from vkc_up.motion.kinds.stages import Stage, run_stages
from vkc_up.motion.place_turns import turned_targets
from vkc_up.motion.results import ActionResult, ActionTimes, FailureCause, SearchFacts, StraightLines
from vkc_up.motion.world import describe_contacts

#: Largest joint change (rad / m) between two neighbouring straight-line states: more means the IK
#: jumped to another branch and the "straight line" would not be one.
MAX_STEP_JUMP = 0.35
#: The shortest part of a stage's distance a straight line may cover and still count.
MIN_LINE_FRACTION = 0.5
#: How far (m) a pre-grasp keeps the hand from the object: more than the replay's 1 mm tolerance,
#: so the timed free motion into it, a fraction of a mm off the planned path, stays out; less than
#: the 9 mm the Husky's fingers pass the arena's 0.2 m cube with.
PRE_GRASP_CLEARANCE = 0.002
#: How near (m) a held object must be to the scene for its place to lift it first.
RESTING_GAP = 0.005


@dataclass(frozen=True)
class GraspStageOptions:
    """Distances of the grasp stages (m); 0 turns a stage off.

    Attributes:
        approach: pre-grasp distance back along the approach axis.
        lift: straight lift of the held object at the end of a pick (and before a place that finds it resting).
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


def line_steps(dist: float, opts: GraspStageOptions) -> int:
    """The IK steps of a straight line of ``dist`` m (a distance that is a whole number of steps but
    for rounding, 0.08 m as the norm of a unit vector times 0.08, has that number)."""
    return max(1, int(np.ceil(dist / opts.step - 1e-9)))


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
    n = line_steps(dist, opts)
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


def joined(*parts: np.ndarray) -> np.ndarray:
    """Paths one after the other, each part's first row dropped where it repeats the last one."""
    out = [parts[0]]
    for p in parts[1:]:
        if len(p) and np.allclose(p[0], out[-1][-1], atol=1e-12):
            p = p[1:]
        out.append(p)
    return np.vstack(out)


def _no_grasp(acm):
    """A copy of the allowed collisions ``acm`` without any grasp allowance: the hand must clear the
    object on the way to the pre-grasp even when an undone earlier pick of it left its allowance."""
    out = acm.copy()
    out.remove_reason("grasp")
    return out


def _contacts(session, q: Mapping[str, float], near: str | None = None) -> list:
    """The contacts at the configuration ``q`` (some VKC joints) under the current rules, and those
    closer than :data:`PRE_GRASP_CLEARANCE` to the object ``near``."""
    w, b = session.world, session.body
    saved = w.get_q(b)
    try:
        w.set_q(b, {**saved, **q})
        out = w.contacts()
        if near is not None and not out:
            out = [c for c in w.contacts(margin=PRE_GRASP_CLEARANCE)
                   if {c.a.owner, c.b.owner} == {near, "robot"}]
        return out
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
    action's joints) from where the free motion ended, the grasp candidate taken, and the gripper
    joint values at which the fingers reach the object (found at the end of the approach)."""

    rows: np.ndarray | None = None
    grasp: int = 0
    closing: Mapping[str, float] | None = None
    approach: float = 0.0


def _pre_grasp_of(ctx, label: str, kind: str, obj, t0, joints, whole_body: bool, acm_before, goals=None):
    """For one grasp of ``obj``: ``(pre-grasps [(q, approach rows)], IK goals, reason, distance)``; the grasp
    allowance in force while the IK and the straight lines are solved, the pre-grasps clear without it.
    ``goals`` (verified grasp configurations, e.g. the look-ahead's) replace the IK."""
    s = ctx.session
    opts = stage_options(s.task)
    xyz, quat = ctx.grasp_target(obj)
    saved = s.allow_grasp(obj.name)
    try:
        ik = IKGoals(list(goals)) if goals else \
            ctx.ik_search(joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                          seed_bounds=ctx.base_seed_bounds(xyz) if whole_body else None)
        if not ik.goals:
            return [], ik, f"no IK for the grasp at ({xyz[0]:.2f}, {xyz[1]:.2f}, {xyz[2]:.2f}): {ik.reason}", 0.0
        tries = []
        for dist in approach_distances(s, opts):
            pre = backed_out(ctx, joints, ik.goals, s.ee_link, lambda d=dist: -approach_axis(s) * d, opts,
                             list(joints), min_fraction=min(1.0, opts.step / dist) if dist > 0 else 1.0)
            s.restore_acm(_no_grasp(acm_before))
            hits = [_contacts(s, p, near=obj.name) for p, _ in pre]
            s.allow_grasp(obj.name)
            clear = [pr for pr, h in zip(pre, hits) if not h]
            full = [pr for pr in clear if len(pr[1]) - 1 >= MIN_LINE_FRACTION * line_steps(dist, opts)]
            tries.append((full or clear, dist, pre, hits))  # a short approach only where no long one is clear
            if full or clear:
                break
    finally:
        s.restore_acm(saved)
    s.restore_acm(_no_grasp(acm_before))
    clear, dist, pre, hits = tries[-1]
    why = "" if clear else (f"no clear straight approach of {dist:g} m to any of {len(ik.goals)} "
                            "grasp configurations (" + (f"the pre-grasp touches: {describe_contacts(hits[0])}"
                                                        if pre else "no straight line out of the grasp") + ")")
    return clear, ik, why, dist


def approach_distances(session, opts: GraspStageOptions, dist: float | None = None) -> list[float]:
    """The pre-grasp (or retreat) distances a stage tries in turn: the task's (``dist``, default its
    approach), then, for a hand whose open fingers reach past the TCP (TIAGo's Hey5: 9.5 cm), that
    much further back, so they clear a handle."""
    from vkc_up.robots.hand_geometry import hand_extent

    dist = opts.approach if dist is None else dist
    extent = hand_extent(session.robot) if session.robot.hand is not None else None
    further = extent.forward if extent is not None and dist > 0 else 0.0
    return [dist] + ([round(dist + further, 4)] if further > opts.step else [])


def pinned(grasp) -> str:
    """A pinned grasp in a few words: its link and offset."""
    x, y, z = grasp.pose.xyz
    return f"link {grasp.link!r} at ({x:.3f}, {y:.3f}, {z:.3f})"


def _free_to_pre_grasp(ctx, label: str, kind: str, obj, t0, joints, whole_body: bool, acm_before,
                       chosen: _Chosen, goals=None) -> ActionResult:
    """The ``pre-grasp`` stage: over the grasp candidates in order (the task's grasp alone when
    ``goals``, its configurations, are given), a free motion (no grasp allowance) to a pre-grasp of
    the first that has one; the scene unchanged on failure."""
    from vkc_up.motion.grasp_candidates import grasp_candidates, with_grasp

    s = ctx.session
    reasons, ik_time, last, path_cause = [], 0.0, IKGoals([]), None
    grasps = [obj.grasp] if goals else grasp_candidates(s, obj)
    for k, g in enumerate(grasps):
        pre, ik, why, dist = _pre_grasp_of(ctx, label, kind, with_grasp(obj, g), t0, joints, whole_body,
                                           acm_before, goals)
        ik_time, last = ik_time + ik.time_s, ik  # the last grasp's seeds and IK
        if pre:
            pre_goals = [p for p, _ in pre]
            res = ctx.plan_to(joints, pre_goals, t0, ctx.base_bounds(s.vkc.q, pre_goals) if whole_body else None,
                              target=ik.query)
            if res.success:
                chosen.rows, chosen.grasp, chosen.approach = pre[res.goal_index][1], k, dist
                return _stage(ctx, label, kind, joints, res.path, t0, **ctx.path_facts(res, ik_s=ik_time),
                              search=SearchFacts(grasp=k, ik_goals=len(ik.goals), states_checked=res.states_checked),
                              ik=ik.ik, seeding=ik.seeding)
            why, path_cause = res.reason, res.cause
        reasons.append(f"grasp {k + 1}: {why}" if len(grasps) > 1 else why)
        if ctx.left(t0) <= 0 or path_cause is FailureCause.START_IN_COLLISION:  # no grasp starts elsewhere
            break
    cause = FailureCause.IK_UNREACHABLE if all("no IK" in r for r in reasons) else \
        path_cause or FailureCause.PATH_NOT_FOUND
    what = f"{obj.name!r}: " if not obj.grasp.pin else f"{obj.name!r}, its pinned grasp ({pinned(obj.grasp)}) only: "
    return ctx.fail(label, kind, what + "; ".join(r[:240] for r in reasons), t0, cause=cause,
                    strict=False, times=ActionTimes(ik_s=ik_time), ik=last.ik, seeding=last.seeding)


def pick_stages(ctx, label: str, kind: str, obj, t0, joints: Sequence[str], *, whole_body: bool,
                acm_before, goals=None) -> list[Stage]:
    """The stages of a pick of ``obj`` (a rigid object, a tool or a handle) by the hand: ``pre-grasp``
    (a free motion, no grasp allowance), ``approach`` (the straight line in, the allowance in force;
    then attached). ``goals``: verified grasp configurations to approach (else the IK's, over the
    grasp candidates)."""
    s = ctx.session
    joints = list(joints)
    opts = stage_options(s.task)
    chosen = _Chosen()

    def approach(c, _t):
        s.allow_grasp(obj.name)
        n = line_steps(chosen.approach, opts)  # straight_line's steps over the whole distance
        out = _stage(c, label, kind, joints, chosen.rows, t0,
                     lines=StraightLines(approach_waypoints=len(chosen.rows),
                                         approach_m=round(chosen.approach * (len(chosen.rows) - 1) / n, 4)))
        if finger_joints(s):  # where the fingers reach the object, found before it joins the chain
            chosen.closing = closing_values(s)
        s.attach(obj.name)
        out.state_after = s.state()
        return out

    stages = [Stage("pre-grasp", lambda c, _t: _free_to_pre_grasp(c, label, kind, obj, t0, joints, whole_body,
                                                                  acm_before, chosen, goals)),
              Stage("approach", approach)]
    if finger_joints(s):
        stages.append(Stage("grasp", lambda c, _t: _fingers_to(c, label, kind, chosen.closing, t0)))
    if obj.kind != "articulated" and opts.lift > 0:  # a handle stays where its joint holds it
        stages.append(Stage("lift", lambda c, _t: _lift(c, label, kind, joints, t0)))
    return stages


def _lift(ctx, label: str, kind: str, joints: Sequence[str], t0) -> ActionResult | None:
    """The ``lift`` stage: the held object (the chain's tip) straight up by the task's lift, so the
    next action starts with it off what it rested on (a tool used next sweeps no table); None (no
    lift) where there is no room above it, a shelf."""
    s = ctx.session
    opts = stage_options(s.task)
    rows = straight_line(ctx, joints, s.vkc.tip_link, (0.0, 0.0, opts.lift), opts)
    return None if rows is None or len(rows) < 2 else _stage(ctx, label, kind, list(joints), rows, t0)


def _fingers_to(ctx, label: str, kind: str, goal, t0) -> ActionResult | None:
    """A finger stage: the gripper joints straight (in joint space) to ``goal``; None (nothing to
    do) when they are there already (a finger that touches the object from the start stays)."""
    s = ctx.session
    rows = finger_rows(s, goal)
    if np.max(np.abs(rows[-1] - rows[0])) < 1e-6:
        return None
    return _stage(ctx, label, kind, finger_joints(s), rows, t0)


def _release(label: str, kind: str, t0) -> list[Stage]:
    """The ``release`` stage (the fingers open to the hand's open values), if the hand has fingers."""
    def release(c, _t):
        return _fingers_to(c, label, kind, {n: c.session.robot.hand.open[n] for n in finger_joints(c.session)}, t0)

    return [Stage("release", release)]


def pick_in_stages(ctx, label: str, kind: str, obj, t0, joints: Sequence[str], *, whole_body: bool,
                   goals=None) -> ActionResult:
    """The staged pick (:func:`pick_stages`) as one result; on failure the scene and the allowed
    collisions are as they were."""
    s = ctx.session
    acm_before = s.world.acm.copy()
    out = run_stages(ctx, label, kind, pick_stages(ctx, label, kind, obj, t0, joints, whole_body=whole_body,
                                                   acm_before=acm_before, goals=goals), t0)
    if not out.success:
        s.restore_acm(acm_before)
    return out


def operate_stages(ctx, label: str, kind: str, obj, value: float, t0, joints: Sequence[str]) -> list[Stage]:
    """The stages of a held articulated ``obj``'s motion to its joint ``value`` and the release:
    ``operate`` (the strategy's closed-chain motion; then the handle is let go: detached) and
    ``retreat`` (straight back along the approach axis, ending clear with the allowance dropped)."""
    s = ctx.session
    joints = list(joints)

    def operate(c, _t):
        out = c.operate(label, kind, obj, value, t0, joints)
        if out.success:
            s.detach(obj.name)  # the fingers open
            out.state_after = s.state()
        return out

    stages = [Stage("operate", operate)]
    if finger_joints(s):
        stages += _release(label, kind, t0)
    if stage_options(s.task).retreat > 0:
        stages.append(Stage("retreat", lambda c, _t: _retreat(c, label, kind, obj.name, joints, t0)))
    return stages


def _transfer(ctx, label: str, kind: str, obj, what: str, target: IKTarget, t0, joints, whole_body: bool,
              seed_bounds, chosen: _Chosen) -> ActionResult:
    """The ``transfer`` stage: place IK, a pre-place above each goal, a free motion to one; when the
    task's ``target`` has no goal with a lowering, the held cube's symmetric turns of it in turn
    (:func:`~vkc_up.motion.place_turns.turned_targets`, measured only then). A failure gives the
    task target's reason."""
    s = ctx.session
    opts = stage_options(s.task)

    def targets():
        yield target
        yield from turned_targets(s, obj, target)

    first = None
    ik_s, tried = 0.0, 0
    for candidate in targets():
        tried += 1
        ik = ctx.ik_search(joints, candidate, t0, seed_bounds=seed_bounds)
        ik_s += ik.time_s
        pre = backed_out(ctx, joints, ik.goals, s.vkc.tip_link, (0.0, 0.0, opts.lower), opts, list(joints)) \
            if ik.goals else []
        if pre:
            break
        first = first or ik
    else:
        ik = first
        turns = f" (nor {tried - 1} symmetric turn(s) of it)" if tried > 1 else ""
        if not ik.goals:
            return ctx.fail(label, kind, f"no IK to put {what}{turns}: {ik.reason}", t0,
                            cause=FailureCause.IK_UNREACHABLE, strict=False, times=ActionTimes(ik_s=ik_s),
                            ik=ik.ik, seeding=ik.seeding)
        return ctx.fail(label, kind, f"no straight lowering of {opts.lower:g} m into any of {len(ik.goals)} "
                        f"place goals{turns}", t0, strict=False, times=ActionTimes(ik_s=ik_s))
    goals = [p for p, _ in pre]
    res = ctx.plan_to(joints, goals, t0, ctx.base_bounds(s.vkc.q, goals) if whole_body else None,
                      target=ik.query)
    if not res.success:
        return ctx.path_failure(label, kind, res, t0, strict=False, times=ActionTimes(ik_s=ik_s))
    chosen.rows = pre[res.goal_index][1]
    return _stage(ctx, label, kind, joints, res.path, t0, **ctx.path_facts(res, ik_s=ik_s))


def _retreat(ctx, label: str, kind: str, name: str, joints, t0) -> ActionResult:
    """The ``retreat`` stage after the release of ``name``: the straight line back along the
    approach axis with the grasp allowance, then the allowance dropped; the end must be clear (long
    fingers retreat further, :func:`approach_distances`)."""
    s = ctx.session
    opts = stage_options(s.task)
    why = ""
    for dist in approach_distances(s, opts, opts.retreat):
        rows = straight_line(ctx, joints, s.ee_link, -approach_axis(s) * dist, opts)
        if rows is None:
            why = why or f"no straight retreat of {dist:g} m from {name!r}"
            continue
        hits = _clear_after(s, dict(zip(joints, rows[-1])))
        if not hits:
            out = _stage(ctx, label, kind, joints, rows, t0)
            s.world.acm.remove_reason("grasp")  # the next action checks the hand against the object
            s.world.refresh()
            out.ends_grasp = True
            return out
        why = f"the retreat from {name!r} ends in contact: {describe_contacts(hits)}"
    return ctx.fail(label, kind, why, t0, strict=False,
                    cause=FailureCause.GOAL_IN_COLLISION if "contact" in why else FailureCause.PATH_NOT_FOUND)


def _resting(session, name: str) -> bool:
    """Whether the held object ``name`` is within :data:`RESTING_GAP` of the scene (not the robot):
    set down on something since its pick lifted it, by a tool's push or pull."""
    return any({c.a.owner, c.b.owner} & {name} and "robot" not in {c.a.owner, c.b.owner}
               for c in session.world.contacts(margin=RESTING_GAP))


def _clear_after(s, q) -> list:
    """The contacts at ``q`` with the grasp allowance dropped (the next action checks the hand
    against the object); the scene is left as it was."""
    saved, q0 = s.world.acm.copy(), s.vkc.q
    s.set_q(q)
    s.world.acm.remove_reason("grasp")
    s.world.refresh()
    try:
        return s.world.contacts()
    finally:
        s.restore_acm(saved)
        s.set_q(q0)


def place_in_stages(ctx, label: str, kind: str, obj, place_name: str, target: IKTarget, t0,
                    joints: Sequence[str], *, whole_body: bool, seed_bounds=None) -> ActionResult:
    """The staged place of ``obj``, held by the hand, at ``target`` (its root's pose): ``lift``,
    ``transfer``, ``lower`` (then released: detached), ``retreat``. On failure the scene is as it was."""
    s = ctx.session
    opts = stage_options(s.task)
    joints = list(joints)
    chosen = _Chosen()
    stages = []
    if opts.lift > 0 and _resting(s, obj.name):  # lifted at its pick unless set down since (by a tool)
        stages.append(Stage("lift", lambda c, _t: _lift(c, label, kind, joints, t0)))
    what = f"{obj.name!r} at {place_name!r}"
    stages.append(Stage("transfer", lambda c, _t: _transfer(c, label, kind, obj, what, target, t0, joints,
                                                            whole_body, seed_bounds, chosen)))

    def lower(c, _t):
        out = _stage(c, label, kind, joints, chosen.rows, t0, lines=StraightLines(lower_waypoints=len(chosen.rows)))
        s.detach(obj.name)  # the fingers open
        out.state_after = s.state()
        return out

    stages.append(Stage("lower", lower))
    if finger_joints(s):
        stages += _release(label, kind, t0)
    if opts.retreat > 0:
        stages.append(Stage("retreat", lambda c, _t: _retreat(c, label, kind, obj.name, joints, t0)))
    return run_stages(ctx, label, kind, stages, t0)
