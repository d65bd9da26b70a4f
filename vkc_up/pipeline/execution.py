"""Execution and sync: every planned path timed, replayed and filmed in a second, independent world.

The planning session rebuilds its chain at the end of every pick and place, and a segment must be
replayed on the chain it was planned on. The *execution* world therefore starts from the task spec,
sees only the timed trajectories, and mirrors the chain changes itself after replaying each segment
(attach what the action picked at the pose the replay reached, detach what it placed). After each
action, and at the end, the two worlds must agree on the robot configuration and every object pose
(``sync_error`` in the records): a disagreement means the replayed motion is not the one planned.

A motion, timing or replay failure is not an exception: the action is recorded with its status and
reason, the run stops there (``stop_on_failure``) and the outputs describe what was done.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Callable, Iterable, Sequence

import numpy as np

from vkc_up.errors import MotionError, TimingError
from vkc_up.pipeline.motion import make_action_runner, plan_motions, world_options
from vkc_up.pipeline.options import PipelineOptions
from vkc_up.pipeline.outputs import write_outputs, write_summary
from vkc_up.pipeline.preparation import Prepared
from vkc_up.pipeline.records import ActionRecord, TaskRun
from vkc_up.pipeline.run_folder import staged_run

if TYPE_CHECKING:
    from vkc_up.motion.results import ActionResult, RobotState
    from vkc_up.motion.session import MotionSession
    from vkc_up.scene import TaskSpec
    from vkc_up.timing import TimedSegment, Trajectory
    from vkc_up.viz.recording import Recording

#: Largest disagreement (rad / m) between the planning and the execution world that counts as in sync.
SYNC_TOLERANCE = 1e-3


def state_error(a: RobotState, b: RobotState) -> float:
    """Largest disagreement between two :class:`~vkc_up.motion.results.RobotState`: base and arm
    joints (m / rad), object positions (m); infinite if they hold different objects."""
    if list(a.held) != list(b.held):
        return float("inf")
    err = max(abs(x - y) for x, y in zip(a.base, b.base))
    err = max([err] + [abs(a.arm[n] - b.arm[n]) for n in a.arm])
    for name, (p, _) in a.object_poses.items():
        if name in b.object_poses:
            err = max(err, float(np.max(np.abs(np.subtract(p, b.object_poses[name][0])))))
    return float(err)


def session_state(session: MotionSession) -> tuple[dict[str, float], list[str], dict[str, np.ndarray]]:
    """What :func:`sync_error` compares of a session: its robot joints, what it holds, where each
    object of its task is (positions); plain data, so it can be sent to another process."""
    q = session.vkc.q
    return ({n: q[n] for n in session.robot_joints}, list(session.vkc.attached),
            {o.name: session.vkc.object_pose(o.name)[:3, 3] for o in session.task.objects})


def state_gap(a: tuple, b: tuple) -> float:
    """Largest disagreement between two :func:`session_state`: robot joints and object positions;
    infinite if they hold different objects."""
    (qa, held_a, pos_a), (qb, held_b, pos_b) = a, b
    err = max(abs(qa[n] - qb[n]) for n in qa)
    if held_a != held_b:
        return float("inf")
    for name, pa in pos_a.items():
        err = max(err, float(np.max(np.abs(pa - pos_b[name]))))
    return float(err)


def sync_error(a: MotionSession, b: MotionSession) -> float:
    """Largest disagreement between two sessions: robot joints and object positions."""
    return state_gap(session_state(a), session_state(b))


#: Spline tolerances (joint-space distance from the collision-checked polyline; the timing's own is a
#: quarter of the verification's 0.02) a segment is timed with again, in turn, when the replay of its
#: trajectory meets a contact: a path planned along an obstacle at zero margin (the PR2's upper arm
#: along the wall as it opens the door) is then a millimetre in it wherever the spline strays to
#: that side. A clear replay keeps the first timing, so only such segments change.
RETIME_SPLINE_TOLERANCES = (1e-3, 2e-4)


def _limits(session: MotionSession, names: Sequence[str], opts: PipelineOptions):
    from vkc_up.timing import LimitDefaults, build_limits

    robot = session.robot
    own = {}  # the robot file's rate limits of the group joints win over the URDF's
    for n in session.arm_joints:
        lim = robot.rate_limits(n)
        fields = {f: getattr(lim, f) for f in ("velocity", "acceleration", "jerk") if getattr(lim, f) is not None}
        if fields and n in names:
            own[n] = fields
    return build_limits(list(names), urdf=session.vkc.limits(), base_joints=session.base_joints,
                        overrides=own,
                        defaults=LimitDefaults(acceleration=opts.timing.acceleration, jerk=opts.timing.jerk))


class Executor:
    """Mirrors the planned actions in the execution world: timing, replay, frames, the recording
    (with an output folder), chain changes."""

    def __init__(self, task: TaskSpec, opts: PipelineOptions, record: bool = False, robot=None) -> None:
        from vkc_up.motion.session import MotionSession

        self.task = task
        self.opts = opts
        self.session = MotionSession(task, world_options=world_options(opts, execution=True), robot=robot)
        self.replay_time = 0.0
        self.render_time = 0.0
        self.film = None
        r = opts.render
        if r.enabled:
            from vkc_up.viz.scene_view import TaskFilm

            self.film = TaskFilm(self.session, task, camera=r.camera, width=r.width,
                                 height=r.height, follow=r.follow, frame_dt=r.frame_dt,
                                 max_frames=r.max_frames_per_action, hold_frames=r.hold_frames)
        self.recorder = None
        self.record_time = 0.0
        if record and opts.record.enabled:
            from vkc_up.viz.recording import RunRecorder

            s = self.session
            self.recorder = RunRecorder(s, _limits(s, s.robot_joints, opts), rate_hz=opts.record.record_hz)
            self.recorder.still(0)

    def capture(self, caption: str, n: int = 1) -> None:
        """``n`` frames of the execution world as it is now (nothing when not rendering)."""
        if self.film is not None:
            self.film.capture(caption, n)

    def run_action(self, rec: ActionRecord, res: ActionResult, caption: str) -> list[TimedSegment] | None:
        """:meth:`run_segment` for each stage of a multi-stage result in turn (the chain may change
        between them), else for the result; the segments, or None when a timing failed."""
        segs = []
        for k, part in enumerate(res.stages or (res,)):
            seg = self.run_segment(rec, part, f"{caption} ({part.stage})" if part.stage else caption,
                                   first=k == 0)
            if seg is None:
                return None
            segs.append(seg)
        return segs

    def run_segment(self, rec: ActionRecord, res: ActionResult, caption: str,
                    first: bool = True) -> TimedSegment | None:
        """Timing, replay and chain mirroring of a successful motion result (one stage of the
        action's when not ``first``: the record sums them up); returns the segment, or None when
        the timing failed (``rec`` says why)."""
        from vkc_up.timing import TimedSegment

        s = self.session
        names = list(res.joint_names)
        held_after = list(res.state_after.held) if res.state_after is not None else list(s.vkc.attached)
        self._attach_for(rec, res, names, held_after)
        traj = self._time(rec, res, names, first)
        if traj is None:
            return None
        rep = self._replay(traj) if self.opts.replay.enabled else None
        for tol in RETIME_SPLINE_TOLERANCES:
            if rep is None or rep.ok:
                break
            closer = self._time(rec, res, names, first, spline_tolerance=tol)
            if closer is None:  # kept as timed before: its replay's contacts stand
                break
            traj, rep = closer, self._replay(closer)
            rec.retimed += 1
        rec.duration_s += float(traj.duration)
        if rep is not None:
            self._count(rec, rep)
        seg = TimedSegment(rec.action, traj, attached=tuple(s.vkc.attached))
        t2 = time.perf_counter()
        if self.film is not None:
            self.film.trajectory(traj, caption)
        t3 = time.perf_counter()
        self.render_time += t3 - t2
        if self.recorder is not None:
            self.recorder.trajectory(traj, rec.index, rec.action, rep.collisions if rep is not None else ())
            self.record_time += time.perf_counter() - t3
        # end state and chain changes
        s.set_q(dict(zip(names, traj.q[-1])))
        for name in list(s.vkc.attached):
            if name not in held_after:
                s.detach(name)
        for name in held_after:
            if name not in s.vkc.attached:
                s.attach(name)
        if res.ends_grasp:  # a retreat: the hand's contact with what it released is over
            s.world.acm.remove_reason("grasp")
            s.world.refresh()
        if res.state_after is not None:
            rec.sync_error = max(rec.sync_error, state_error(res.state_after, s.state()))
        return seg

    def _attach_for(self, rec: ActionRecord, res: ActionResult, names: list[str],
                    held_after: list[str]) -> None:
        """Bring the execution chain to the one the path was planned on, and allow the grasps of
        what the action picks (its contacts at the end of the path are the grasp)."""
        s = self.session
        # a path planned on a chain the action itself extended before the path begins (a reach
        # returned only as the start of the operate phase): attach those objects where it starts
        during = [o for o in res.chain_at_start or () if o not in s.vkc.attached]
        if res.note:
            rec.note = res.note
        for name in during:
            s.allow_grasp(name)
            s.set_q({n: v for n, v in zip(names, res.path[0]) if n in s.vkc.joint_names})
            s.attach(name)
        missing = [n for n in names if n not in s.vkc.joint_names]
        if missing:
            raise MotionError(f"{rec.action}: execution world lacks joints {missing}")
        picked = [o for o in held_after if o not in s.vkc.attached]
        for name in picked:
            s.allow_grasp(name)

    def _time(self, rec: ActionRecord, res: ActionResult, names: list[str], first: bool = True,
              spline_tolerance: float | None = None) -> Trajectory | None:
        """Time-parameterise and verify the path (its spline within ``spline_tolerance`` of the
        polyline, None: the timing's default); None if that fails: a first timing (no tolerance
        given) has ``rec`` say why, a closer one leaves the record as it was."""
        from vkc_up.timing import PathOptions, VerificationOptions, parameterize
        from vkc_up.timing.parameterize import DEFAULT_RATE_HZ
        from vkc_up.timing.replay import grasp_error_hook

        s = self.session
        t0 = time.perf_counter()
        try:
            limits = _limits(s, names, self.opts)
            tol = self.opts.timing.position_tolerance
            hook, vopts = None, VerificationOptions(position_tol=tol)
            if res.hold is not None and s.vkc.attached:
                # closed chain (Eq. 3): the object's base must stay put along the *timed* trajectory
                hook = grasp_error_hook(s.world, "vkc", res.hold.tip_link, res.hold.tip_pose)
                vopts = VerificationOptions(position_tol=tol, closed_chain_tolerance=1.0)
            traj = parameterize(res.path, names, limits, method=self.opts.timing.method,
                                rate_hz=self.opts.timing.rate_hz or DEFAULT_RATE_HZ,
                                path_options=PathOptions(position_tolerance=tol, spline_tolerance=spline_tolerance),
                                verify_options=vopts, closed_chain=hook)
            rec.closed_chain_checked = rec.closed_chain_checked or hook is not None
        except TimingError as err:
            rec.timing_time_s += time.perf_counter() - t0
            if spline_tolerance is None:
                rec.stage, rec.reason = "timing", str(err)
            return None
        rec.timing_time_s += time.perf_counter() - t0
        rec.verified = bool(getattr(traj.report, "ok", False)) and (first or rec.verified)
        return traj

    def _replay(self, traj: Trajectory):
        """Replay the timed trajectory with a collision report: the
        :class:`~vkc_up.timing.replay.ReplayReport`."""
        from vkc_up.timing.replay import ReplayOptions, replay

        t1 = time.perf_counter()
        rep = replay(self.session.world, "vkc", traj,
                     options=ReplayOptions(max_reported=3, margin=-self.opts.replay.tolerance))
        self.replay_time += time.perf_counter() - t1
        return rep

    @staticmethod
    def _count(rec: ActionRecord, rep) -> None:
        """The replay of a segment's kept trajectory into ``rec``."""
        rec.replay_states += rep.states_checked
        rec.replay_collisions += rep.colliding_states
        if not rep.ok and not rec.first_collision:
            rec.first_collision = rep.summary()

    def recording(self, run: TaskRun):
        """The run's :class:`~vkc_up.viz.recording.Recording` with its actions' outcomes (None when
        not recording); the time it takes is added to ``record_time``."""
        if self.recorder is None:
            return None
        t0 = time.perf_counter()
        out = self.recorder.finish([(r.index, r.action, r.status, r.reason) for r in run.actions],
                                   run.success, run.reason)
        self.record_time += time.perf_counter() - t0
        return out

    def close(self) -> None:
        self.session.close()


def execute(prep: Prepared) -> TaskRun:
    """Run motion, timing, replay and outputs for a :class:`Prepared` task (see
    :func:`~vkc_up.pipeline.run_task`).

    Motion is planned for the whole plan first (:func:`~vkc_up.pipeline.motion.plan_motions`, which
    may re-plan a pick when the action after it fails), then every planned path is timed, replayed
    and rendered in the execution world, in order. With ``options.execution_process`` the execution
    world lives in a child process (:mod:`vkc_up.pipeline.execution_child`) that times, replays and
    renders each action as soon as its motion is planned, beside the motion planning of the next ones;
    the outputs are the same.
    """
    from vkc_up.motion.session import MotionSession

    opts = prep.options
    t_start = time.perf_counter()
    run = TaskRun(prep.task.name, opts, prep.plan)
    run.actions = [ActionRecord(i + 1, a) for i, a in enumerate(prep.plan.plan)]
    planning = prep.session if prep.session is not None else \
        MotionSession(prep.task, world_options=world_options(opts), robot=prep.robot)
    prep.session = None  # closed below, a Prepared runs once
    executor = None
    try:
        record = prep.out is not None
        if opts.execution_process:
            from vkc_up.pipeline.execution_child import ExecutionChild

            executor = ExecutionChild(prep.task, opts, record, planning.robot, len(run.actions))
        else:
            executor = Executor(prep.task, opts, record=record, robot=planning.robot)
        runner = make_action_runner(planning, opts)
        on_planned = executor.offer if opts.execution_process else None
        results = plan_motions(runner, run.actions, opts, opts.motion_progress, on_planned=on_planned)
        t_motion = sum(r.motion_time_s for r in run.actions)
        # the planning session is at the end state now; the executor replays from the start
        if opts.execution_process:
            times, film, recording = executor.finish(run, results, session_state(planning))
        else:
            steps = zip(run.actions, [*results, None])
            end = (len(results), session_state(planning))
            times, recording = replay_run(run, steps, lambda: end, executor)
            film = executor.film
        return _finish(prep, run, t_start, t_motion, times, film, recording)
    finally:
        planning.close()
        if executor is not None:
            executor.close()


def _finish(prep: Prepared, run: TaskRun, t_start: float, t_motion: float, times: dict[str, float],
            film, recording) -> TaskRun:
    """The run's times, and its outputs written when it has an output folder."""
    run.times = {"plan": prep.plan_time_s, "motion": t_motion} | \
        {k: times[k] for k in ("timing", "replay", "render")}
    if prep.out is None:
        run.times["total"] = prep.plan_time_s + (time.perf_counter() - t_start)
        return run
    run.times["record"] = times["record"]
    with staged_run(prep.out) as folder:  # moved into prep.out only when every file is written
        t_w = time.perf_counter()
        write_outputs(run, prep, folder, film, recording)  # adds the recording's write to "record"
        run.times["render"] += time.perf_counter() - t_w - (run.times["record"] - times["record"])
        run.times["total"] = prep.plan_time_s + (time.perf_counter() - t_start)
        write_summary(run, folder)
    return run


def replay_run(run: TaskRun, steps: Iterable[tuple[ActionRecord, ActionResult | None]],
               planning_end: Callable[[], tuple[int, tuple]],
               executor: Executor) -> tuple[dict[str, float], Recording | None]:
    """Everything the execution world does with a run's planned motions: :func:`_replay_actions`
    over ``steps``, the end-state check against the planning world (``planning_end()``: how many
    actions had their motion planned, and the planning world's :func:`session_state` at its end),
    the outcome, the closing frames and the recording. Returns the stages' wall times (``timing``,
    ``replay``, ``render``, ``record``) and the recording (None when not recording)."""
    t_timing = _replay_actions(run, steps, executor)
    n_results, planning_state = planning_end()
    _check_end_state(run, n_results, planning_state, executor.session)
    run.end_state = executor.session.state()
    _conclude(run, executor)
    run.trajectory_duration_s = float(sum(seg.trajectory.duration for seg in run.segments))
    times = {"timing": t_timing, "replay": executor.replay_time, "render": executor.render_time}
    recording = executor.recording(run)
    times["record"] = executor.record_time
    return times, recording


def _replay_actions(run: TaskRun, steps: Iterable[tuple[ActionRecord, ActionResult | None]],
                    executor: Executor) -> float:
    """Time, replay and film every action whose motion was planned, in order, judging each; stops
    after the first failure when ``stop_on_failure``. ``steps`` pairs each record with its motion
    result, the action whose motion failed (if any) last with None. Returns the total timing wall
    time, s."""
    opts = run.options
    t_timing = 0.0
    executor.capture(f"{run.task}: start", opts.render.hold_frames)
    for rec, res in steps:
        if res is None:  # the action whose motion failed
            if rec.status in ("failed", "timeout") and opts.progress is not None:
                opts.progress(rec)
            break
        segs = executor.run_action(rec, res, f"{rec.index}/{len(run.actions)} {rec.action}")
        t_timing += rec.timing_time_s
        if _judge(rec, segs):
            run.segments.extend(segs)
        if opts.progress is not None:
            opts.progress(rec)
        if not rec.ok and opts.stop_on_failure:
            break
    return t_timing


def _judge(rec: ActionRecord, segs: list[TimedSegment] | None) -> bool:
    """Set the status of a replayed action; True if its timed segments belong to the outputs
    (every segment that was timed, also one whose replay failed, so that it can be inspected)."""
    if segs is None:
        rec.status = "failed"
        return False
    if rec.replay_collisions:
        rec.status, rec.stage, rec.reason = "failed", "replay", rec.first_collision
    elif rec.sync_error > SYNC_TOLERANCE:
        rec.status, rec.stage = "failed", "replay"
        rec.reason = (f"the execution world ends the action {rec.sync_error:.4f} away from "
                      "the planned state")
    else:
        rec.status, rec.reason = "ok", ""
    return True


def _check_end_state(run: TaskRun, n_results: int, planning_state: tuple,
                     execution: MotionSession) -> None:
    """Mark what was planned but not run as skipped; when every action ran, the two worlds must
    end in the same state (the last action fails in the replay stage otherwise)."""
    for rec in run.actions:
        if rec.status == "planned":
            rec.status = "skipped"
    done = [r for r in run.actions if r.ok]
    if len(done) == n_results and n_results == len(run.actions):
        err = state_gap(planning_state, session_state(execution))
        if err > SYNC_TOLERANCE:
            last = run.actions[-1]
            last.status, last.stage = "failed", "replay"
            last.reason = f"the execution world ends {err:.4f} away from the planned end state"


def _conclude(run: TaskRun, executor: Executor) -> None:
    """``run.success`` and ``run.reason`` from the records, and the closing frames of the film."""
    failed = [r for r in run.actions if r.status in ("failed", "timeout")]
    run.success = not failed and all(r.ok for r in run.actions)
    run.status = "succeeded" if run.success else \
        "timeout" if any(r.status == "timeout" for r in failed) else "failed"
    run.reason = "" if run.success else (
        f"action {failed[0].index} {failed[0].action} failed ({failed[0].stage}): {failed[0].reason}"
        if failed else "not every action ran")
    if executor.film is not None:
        tail = "done" if run.success else f"FAILED at action {failed[0].index}" if failed else "stopped"
        executor.capture(f"{run.task}: {tail}", max(3, 2 * run.options.render.hold_frames))
