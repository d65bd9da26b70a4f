"""Motion orchestration: the motion layer's plan execution (retries, pick backtracking) on the records.

The planning world is the runner's :class:`~vkc_up.motion.session.MotionSession`; it rebuilds its
chain at every pick and place, so the actions are planned in plan order and each starts where the
previous one ended.
"""

from __future__ import annotations

import copy
from typing import Callable, Sequence

from vkc_up.pipeline.options import PipelineOptions
from vkc_up.pipeline.records import ActionRecord


def plan_execution_options(opts: PipelineOptions):
    """The motion layer's :class:`~vkc_up.motion.options.PlanExecutionOptions` of ``opts``."""
    from vkc_up.motion.plan_options import PlanExecutionOptions

    return PlanExecutionOptions(joint_goal_tolerance=opts.motion.joint_goal_tolerance)


def _copy_step(rec: ActionRecord, step) -> None:
    """Copy a motion layer :class:`~vkc_up.motion.plan_exec.PlanStep` into its record."""
    rec.reason, rec.attempts, rec.backtracks = step.reason, step.attempts, step.backtracks
    rec.evaluations = step.evaluations
    rec.motion_time_s = step.time_s
    if step.note:
        rec.note = step.note
    if not step.success:
        rec.status, rec.stage = "failed", "motion"
        cause = step.result.cause if step.result is not None else None
        rec.cause = "" if cause is None else str(cause)
        rec.failure = step.result.record() if step.result is not None else None
        return
    res = step.result
    rec.kind = res.kind
    rec.base_cost, rec.arm_cost = float(res.base_cost), float(res.arm_cost)
    rec.n_waypoints = int(len(res.path))
    rec.max_grasp_error = None if res.max_grasp_error is None else \
        [float(v) for v in res.max_grasp_error]
    rec.status = "planned"


def _copied(rec: ActionRecord, step) -> ActionRecord:
    """A copy of ``rec`` as the final copy of its (successful) step makes it."""
    out = copy.copy(rec)
    _copy_step(out, step)
    return out


def plan_motions(runner, records: Sequence[ActionRecord], opts: PipelineOptions,
                 progress: Callable[[ActionRecord], None] | None = None,
                 on_planned: Callable[[list[tuple[ActionRecord, object]]], None] | None = None) -> list:
    """Motion for every action in order on the runner's session: the motion layer's plan
    execution (:meth:`~vkc_up.motion.actions.ActionRunner.execute_plan`: retries with a growing
    budget, the joint-goal tolerance, backtracking to the pick before a failing action), its steps
    copied into ``records``.

    ``on_planned`` is called after each action's motion planning with the (record, result) of every
    action planned so far with success, the records copies as the final ones will read unless a
    later backtrack re-plans the action (only the next action's may).

    Returns:
        The successful :class:`~vkc_up.motion.results.ActionResult` of each action, in order, up to
        the first failure (whose record then has status ``failed``).
    """
    from vkc_up.motion.budget import MotionTimeout
    from vkc_up.motion.results import FailureCause

    records = list(records)
    done: list[ActionRecord] = []
    steps: list = []

    def on_step(step) -> None:
        rec = records[len(done)]
        done.append(rec)
        steps.append(step)
        _copy_step(rec, step)
        if progress is not None:
            progress(rec)
        if on_planned is not None:
            on_planned([(_copied(r, st), st.result) for r, st in zip(done, steps) if st.success])

    meter = runner.session.world.meter
    meter.cap(opts.motion.budget.time_limit_s)  # the outer cap only: it ends the run, never steers it
    try:
        run = runner.execute_plan([r.action for r in records], plan_execution_options(opts), on_step)
    except MotionTimeout as err:
        if len(done) < len(records):
            rec = records[len(done)]
            rec.status, rec.stage, rec.reason = "timeout", "motion", str(err)
            rec.cause = str(FailureCause.TIMEOUT)
        return [st.result for st in steps if st.success]
    finally:
        meter.cap(None)
    for rec, step in zip(records, run.steps):  # a backtrack re-plans the pick before a failure
        if step.success:
            _copy_step(rec, step)
    return [st.result for st in run.steps if st.success]


def _motion_options(opts: PipelineOptions):
    from dataclasses import replace

    from vkc_up.motion.options import MotionOptions

    mo = opts.motion.options if opts.motion.options is not None else MotionOptions()
    return replace(mo, budget=opts.motion.budget, strict=False)


def make_action_runner(session, opts: PipelineOptions, motion_options=None):
    """The motion layer's action runner for ``opts.motion.backend`` (``rrt`` or ``trajopt``)."""
    from vkc_up.motion.backends import make_runner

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

