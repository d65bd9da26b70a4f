"""Motion orchestration: one motion-layer call per plan action, with retries and pick backtracking.

The planning world is the runner's :class:`~vkc_up.motion.session.MotionSession`; it rebuilds its
chain at every pick and place, so the actions are planned in plan order and each starts where the
previous one ended.
"""

from __future__ import annotations

import time
from typing import Callable, Sequence

from vkc_up.errors import MotionError
from vkc_up.pipeline.options import PipelineOptions
from vkc_up.pipeline.records import ActionRecord


def _accepts_next_action(runner) -> bool:
    import inspect

    try:
        return "next_action" in inspect.signature(runner.execute).parameters
    except (TypeError, ValueError):
        return False


def _plan_action(runner, rec: ActionRecord, attempts: int, next_action: str | None = None,
                 budget_growth: float = 1.0, joint_tolerance: float = 0.0):
    """Motion for one action, up to ``attempts`` tries; returns the successful result or None.

    ``next_action`` is passed on to the runner when it supports a look-ahead (a pick of a handle
    chosen so that the following place can move the object). Attempt k runs with the phase budget
    times ``budget_growth ** (k - 1)``."""
    from vkc_up.motion.tool_use import move_to_tool_pick, place_pushed

    res = None
    kw = {"next_action": next_action} if next_action and _accepts_next_action(runner) else {}
    base_budget = runner.options.phase_budget_s
    for attempt in range(1, attempts + 1):
        rec.attempts += 1
        # a retry gets a larger budget (a narrow passage may need more RRT samples than the first)
        runner.options.phase_budget_s = base_budget * budget_growth ** (attempt - 1)
        try:
            res = place_pushed(runner, rec.action)  # an object held through a tool: planar push
            if res is None:  # conventional: drive so that the held tool reaches the next pick
                res = move_to_tool_pick(runner, rec.action, next_action)
            if res is None:
                res = runner.execute(rec.action, **kw)
        except MotionError as err:  # cannot be posed in this state: not retried
            rec.reason = str(err)
            return None
        finally:
            runner.options.phase_budget_s = base_budget
        if res.success:
            rec.reason = ""
            return res
        rec.reason = res.reason
    if res is not None and joint_tolerance > 0:
        return _settle_within_tolerance(runner, rec, res, joint_tolerance)
    return None


def _settle_within_tolerance(runner, rec: ActionRecord, failed, tol: float):
    """An articulated place whose closed-chain motion stopped short of the goal value, but within
    ``tol`` of it (the authors' joint-goal tolerance is +-0.05): plan to the value it reached
    instead, and record by how much the goal was missed. Returns the result or None."""
    from vkc_up.motion.actions import parse_action

    reached = failed.details.get("reached")
    name, args = parse_action(rec.action)
    s = runner.session
    if reached is None or name != "place-vkc" or len(args) != 3 or not s.vkc.attached:
        return None
    obj = s.object_spec(args[0])
    if obj.kind != "articulated" or s.vkc.attached[-1] != obj.name:
        return None
    goal = runner.local_state(rec.action, obj, args[1]).value
    jname, goal_vkc = s.vkc_value(obj.name, obj.joint, goal)
    if abs(float(reached) - goal_vkc) > tol or abs(float(reached) - goal_vkc) < 1e-9:
        return None
    e = s.joint_map.joints[jname]
    value = (float(reached) - e.offset) / e.sign  # back to the object's own convention
    t0 = time.perf_counter()
    out = runner.operate(f"({name} {' '.join(args)})", "place-articulated", obj, value, t0, s.robot_joints)
    if not out.success:
        return None
    s.detach(obj.name)
    out.state_after = s.state()
    rec.note = (f"stopped {abs(value - goal):.4f} short of {args[1]} ({obj.joint} = {goal:g}); "
                f"accepted within the joint-goal tolerance {tol:g} (reason it stopped: {rec.reason})")
    rec.reason = ""
    return out


def _snapshot(session):
    return dict(session.vkc.q), session.world.acm.copy(), list(session.vkc.attached)


def _undo_pick(session, snap, name: str) -> None:
    """Roll a pick back: detach ``name``, restore the configuration and the allowed collisions."""
    q, acm, _ = snap
    session.undo_pick(name, q, acm)


def plan_motions(runner, records: Sequence[ActionRecord], opts: PipelineOptions,
                 progress: Callable[[ActionRecord], None] | None = None) -> list:
    """Motion for every action in order on the runner's session, with backtracking.

    When an action fails and the one before it was a pick, the pick is rolled back and planned again
    (new IK goals and samples: the grasp configuration decides whether e.g. a drawer can be pulled
    out without the base hitting the table behind it), up to ``opts.motion.backtracks`` times per action.

    Returns:
        The successful :class:`~vkc_up.motion.results.ActionResult` of each action, in order, up to
        the first failure (whose record then has status ``failed``).
    """
    session = runner.session
    results: list = []
    snaps: list = []
    for k, rec in enumerate(records):
        t0 = time.perf_counter()
        snap = _snapshot(session)
        nxt = records[k + 1].action if k + 1 < len(records) else None
        res = _plan_action(runner, rec, opts.motion.attempts, nxt, opts.motion.budget_growth,
                           opts.motion.joint_goal_tolerance)
        back = 0
        while res is None and k > 0 and back < opts.motion.backtracks and records[k - 1].kind in _PICK_KINDS:
            back += 1
            prev, prev_res = records[k - 1], results[-1]
            picked = [o for o in prev_res.state_after.held if o not in snaps[-1][2]]
            _undo_pick(session, snaps[-1], picked[0] if picked else "")
            again = _plan_action(runner, prev, 1, rec.action)
            if again is None:  # the pick itself no longer works here: keep the first one
                res = None
                prev_res2 = _plan_action(runner, prev, opts.motion.attempts, rec.action, opts.motion.budget_growth)
                if prev_res2 is None:
                    break
                again = prev_res2
            results[-1] = again
            prev.base_cost, prev.arm_cost = float(again.base_cost), float(again.arm_cost)
            prev.n_waypoints = int(len(again.path))
            snap = _snapshot(session)
            res = _plan_action(runner, rec, opts.motion.attempts, nxt, opts.motion.budget_growth,
                           opts.motion.joint_goal_tolerance)
        rec.backtracks = back
        rec.motion_time_s = time.perf_counter() - t0
        if res is None:
            rec.status, rec.stage = "failed", "motion"
            if progress is not None:
                progress(rec)
            return results
        rec.kind = res.kind
        rec.base_cost, rec.arm_cost = float(res.base_cost), float(res.arm_cost)
        rec.n_waypoints = int(len(res.path))
        rec.max_grasp_error = None if res.max_grasp_error is None else \
            [float(v) for v in res.max_grasp_error]
        rec.status = "planned"
        results.append(res)
        snaps.append(snap)
        if progress is not None:
            progress(rec)
    return results


_PICK_KINDS = ("pick", "arm-pick")


def _motion_options(opts: PipelineOptions):
    from dataclasses import replace

    from vkc_up.motion.actions import MotionOptions

    mo = replace(opts.motion.options) if opts.motion.options is not None else \
        MotionOptions(phase_budget_s=opts.motion.phase_budget_s)
    mo.strict = False
    return mo


def make_action_runner(session, opts: PipelineOptions, motion_options=None):
    """The motion layer's action runner for ``opts.motion.backend`` (``rrt`` or ``trajopt``)."""
    from vkc_up.motion.trajopt.backend import make_runner

    mo = motion_options if motion_options is not None else _motion_options(opts)
    return make_runner(session, opts.motion.backend, mo, seed=opts.seed)


def world_options(opts: PipelineOptions, execution: bool = False):
    """The :class:`~vkc_up.motion.world.WorldOptions` of the pipeline's worlds.

    The execution world (``execution=True``) extends the depth to which pairs overlapping at the
    start (a door frame set into its wall) may overlap by ``opts.replay.tolerance``, as it does for
    every other pair: the timed spline between two closed-chain waypoints may let the frame move
    by a fraction of a millimetre."""
    from vkc_up.motion.world import WorldOptions

    d = WorldOptions()
    touch = d.touch_tolerance + (opts.replay.tolerance if execution else 0.0)
    return WorldOptions(margin=opts.motion.world_margin, touch_tolerance=touch)

