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
kept when it covers at least :data:`MIN_LINE_FRACTION` of its distance.

Allowed contacts (:meth:`~vkc_up.motion.session.MotionSession.allow_grasp`): only the hand's
contact links and the object's attach group, and only from the pre-grasp to the release and during
the retreat; the free motion to the pre-grasp is planned with no allowance (the hand must clear the
object), and after the retreat the allowance is dropped, so the next action starts with the hand
checked against the object it just released. The retreat is returned as the place result's
``follow`` (its own chain: the object no longer in it), which the execution world times and
replays as a segment of its own after detaching.

The stages use the runner's path producer (:meth:`~vkc_up.motion.actions.ActionRunner.plan_to`)
for the free motions, so both motion back-ends and both encodings run the same stages.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping, Sequence

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.motion.ik import IKTarget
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


def straight_line(runner, joints: Sequence[str], link: str, displacement: Sequence[float],
                  opts: GraspStageOptions) -> np.ndarray | None:
    """Rows over ``joints`` that move ``link`` from where it is now by the world ``displacement``
    (or at least :data:`MIN_LINE_FRACTION` of it) with its orientation kept, collision-checked;
    None if no such line exists. The world is left at the start configuration."""
    s = runner.session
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
            q_next = runner.near_ik({**start, **q}, target, budget=opts.ik_budget, spread=0.2,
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
    return np.array(rows) if len(rows) - 1 >= MIN_LINE_FRACTION * n else None


def backed_out(runner, joints: Sequence[str], goals: Sequence[Mapping[str, float]], link: str,
               displacement, opts: GraspStageOptions, arm: Sequence[str]):
    """For each goal the straight line from the displaced pose into it: ``[(pre_goal, rows)]``
    (``rows`` over ``arm``, ending at the goal), for the goals that have one, in their order."""
    s = runner.session
    w, b = s.world, s.body
    saved = w.get_q(b)
    out = []
    try:
        for g in goals:
            w.set_q(b, {**saved, **g})
            d = displacement() if callable(displacement) else displacement
            rows = straight_line(runner, arm, link, d, opts)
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


def staged_pick(runner, label: str, kind: str, obj, t0, joints: Sequence[str], *, whole_body: bool,
                acm_before):
    """Grasp IK, a pre-grasp backed out from each grasp, a free motion to a pre-grasp planned with
    the allowed collisions ``acm_before`` (no grasp allowance), the straight approach. The grasp
    allowance must be in force on entry (and is on return); on success the session is at the grasp."""
    s = runner.session
    opts = stage_options(s.task)
    xyz, quat = runner.grasp_target(obj)
    goals, why, t_ik = runner.ik_goals(joints, IKTarget(s.vkc.tip_link, xyz, quat), t0,
                                       seed_bounds=runner.base_seed_bounds(xyz) if whole_body else None)
    if not goals:
        return runner.fail(label, kind, f"no IK for the grasp of {obj.name!r} at ({xyz[0]:.2f}, "
                           f"{xyz[1]:.2f}, {xyz[2]:.2f}): {why}", t0, ik_time_s=t_ik, **runner.ik_details)
    arm = list(joints)
    pre = backed_out(runner, joints, goals, s.ee_link, lambda: -approach_axis(s) * opts.approach, opts, arm)
    grasp_acm = s.world.acm
    s.restore_acm(acm_before.copy())  # the free motion: the hand must clear the object
    try:
        hits = [_contacts(s, p) for p, _ in pre]
        if pre and not any(not h for h in hits):
            why = f"the pre-grasp touches: {describe_contacts(hits[0])}"
        else:
            why = "no straight line out of the grasp"
        pre = [pr for pr, h in zip(pre, hits) if not h]
        if not pre:
            return runner.fail(label, kind, f"none of {len(goals)} grasps of {obj.name!r} has a clear "
                               f"straight approach of {opts.approach:g} m ({why})", t0, ik_time_s=t_ik)
        goals_pre = [p for p, _ in pre]
        res = runner.plan_to(joints, goals_pre, t0, runner.base_bounds(s.vkc.q, goals_pre) if whole_body else None)
    finally:
        s.restore_acm(grasp_acm)
    if not res.success:
        return runner.fail(label, kind, res.reason, t0, ik_time_s=t_ik)
    free = full_rows(s, joints, res.path)
    s.set_q(dict(zip(joints, res.path[-1])))
    approach = full_rows(s, arm, pre[res.goal_index][1])
    out = runner.result(label, kind, s.vkc.joint_names, joined(free, approach), t0, ik_time_s=t_ik,
                        rrt_time_s=res.time_s, ik_goals=len(goals), approach_waypoints=len(approach),
                        states_checked=res.states_checked)
    s.set_q(dict(zip(s.vkc.joint_names, out.path[-1])))
    return out


def staged_place(runner, label: str, kind: str, target: IKTarget, t0, joints: Sequence[str], *,
                 whole_body: bool, seed_bounds=None):
    """Lift, a free motion to a pre-place backed out upwards from each place goal, the straight
    lowering; on success the session is at the place (the object still attached), on failure
    where it was."""
    s = runner.session
    opts = stage_options(s.task)
    arm, tip, q0 = list(joints), s.vkc.tip_link, s.vkc.q
    up = np.array([0.0, 0.0, 1.0])
    lift = straight_line(runner, arm, tip, up * opts.lift, opts) if opts.lift > 0 else None
    lifted = lift is not None
    if lift is None:  # no room above (a shelf): the free motion starts where the object stands
        lift = np.array([[q0[n] for n in arm]])
    s.set_q(dict(zip(arm, lift[-1])))
    lift_rows = full_rows(s, arm, lift)
    goals, why, t_ik = runner.ik_goals(joints, target, t0, seed_bounds=seed_bounds)
    pre = backed_out(runner, joints, goals, tip, up * opts.lower, opts, arm) if goals else []
    res = runner.plan_to(joints, [p for p, _ in pre], t0,
                         runner.base_bounds(s.vkc.q, [p for p, _ in pre]) if whole_body else None) if pre else None
    if res is None or not res.success:
        s.set_q(q0)
        reason = (f"no IK for the place: {why}" if not goals else
                  f"no straight lowering of {opts.lower:g} m into any of {len(goals)} place goals"
                  if not pre else res.reason)
        return runner.fail(label, kind, reason, t0, ik_time_s=t_ik)
    free = full_rows(s, joints, res.path)
    s.set_q(dict(zip(joints, res.path[-1])))
    lower = full_rows(s, arm, pre[res.goal_index][1])
    out = runner.result(label, kind, s.vkc.joint_names, joined(lift_rows, free, lower), t0, ik_time_s=t_ik,
                        rrt_time_s=res.time_s, lifted=lifted, lower_waypoints=len(lower))
    s.set_q(dict(zip(s.vkc.joint_names, out.path[-1])))
    return out


def release_and_retreat(runner, label: str, name: str, out, t0, joints: Sequence[str]):
    """Detach ``name``, then the straight retreat of the hand (the grasp allowance still in force),
    then the allowance dropped: ``out`` gets the state after the release and the retreat as its
    ``follow``. Returns ``out``, or a failed result with the object attached again and the session
    as it was when the retreat cannot be made or ends in collision."""
    s = runner.session
    opts = stage_options(s.task)
    s.detach(name)
    out.state_after = s.state()
    joints = list(joints)
    rows = straight_line(runner, joints, s.ee_link, -approach_axis(s) * opts.retreat, opts)
    q_release = s.vkc.q
    saved = s.world.acm.copy()
    if rows is not None:
        s.set_q(dict(zip(joints, rows[-1])))
        s.world.acm.remove_reason("grasp")  # the next action checks the hand against the object
        s.world.refresh()
    if rows is None or s.world.in_collision():
        why = ("no straight retreat" if rows is None else "the retreat ends in collision")
        s.restore_acm(saved)
        s.set_q(q_release)
        s.attach(name)
        return runner.fail(label, out.kind, f"{why} of {opts.retreat:g} m from {name!r} after its release", t0)
    if len(rows) > 1:  # a retreat of 0 m (the task's choice) is no motion
        out.follow = runner.result(label, "retreat", joints, rows, t0)
        out.follow.state_after = s.state()
    return out


def pick_in_stages(runner, label: str, kind: str, obj, t0, joints: Sequence[str], *, whole_body: bool,
                   acm_before):
    """:func:`staged_pick` over ``obj``'s grasp candidates
    (:func:`~vkc_up.motion.grasp_candidates.grasp_candidates`) in order, until one succeeds; the
    result names the grasp taken in ``details["grasp"]`` (its index among the candidates)."""
    from vkc_up.motion.grasp_candidates import grasp_candidates, with_grasp

    cands = grasp_candidates(runner.session, obj)
    reasons = []
    out = None
    for k, g in enumerate(cands):
        with runner.using(replace(runner.options, strict=False)):
            out = staged_pick(runner, label, kind, with_grasp(obj, g), t0, joints, whole_body=whole_body,
                              acm_before=acm_before)
        if out.success:
            out.details["grasp"] = k
            return out
        reasons.append(f"grasp {k + 1}: {out.reason}")
        if runner.left(t0) <= 0:
            break
    why = reasons[0] if len(reasons) == 1 else f"{len(reasons)} grasps tried: " + "; ".join(r[:200] for r in reasons)
    return runner.fail(label, kind, why, t0, **(out.details if out is not None else {}))
