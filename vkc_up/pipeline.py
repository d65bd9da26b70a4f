"""The whole pipeline on one task: task plan -> motion per action -> timing -> replay -> outputs.

:func:`run_task` composes the areas of the library (design notes, section 2)::

    task spec ──► vkc_up.plan (UP problem, Fast Downward / LAPKT, validated plan)
              ──► motion: one action-runner call per plan action on a MotionSession (planning world;
                  RRT-Connect or trajopt back-end; an object held through a tool is placed by the
                  planar push of vkc_up.motion.tool_use; a failing action re-plans the pick before it)
              ──► timing: vkc_up.timing.parameterize (TOPPRA or Ruckig) + verification of each path
              ──► replay: each timed segment driven through a second, independent world (the
                  *execution* world: it starts from the task spec and only ever sees the timed
                  trajectories and the picks / places they end in), collision report per action,
                  frames rendered with PyBullet's TinyRenderer
              ──► outputs: plan.json, trajectory.json / .csv, summary.json, demo.gif

Two worlds are used because the planning session rebuilds its chain at the end of every pick and
place: a segment must be replayed on the chain it was planned on. The execution world therefore
mirrors the chain changes itself, after replaying each segment (attach what the action picked at the
pose the replay reached, detach what it placed), and the pipeline checks that both worlds agree on
the robot configuration and every object pose after each action (``sync_error`` in the summary).

Everything a user can get wrong is checked before the long work starts (:func:`prepare`): the task
(name or YAML file; model files that do not exist), the options, the output folder (must be
writable), the plan (a goal the scene cannot satisfy is a :class:`~vkc_up.errors.PlanningError`) and
the motion scene (every model loads). Failures raise a :class:`~vkc_up.errors.VkcError` subclass and
write nothing. A motion, timing or replay failure *during* the run is not an exception: the action is
recorded with its status and reason, the run stops there (``stop_on_failure``) and the outputs
describe what was done, with ``success: false``.

Example::

    import vkc_up
    run = vkc_up.run_task("drawer", out="out/drawer", seed=0)
    run.success, [a.status for a in run.actions], run.outputs["animation"]
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from vkc_up.atomic_io import write_text_atomic
from vkc_up.errors import MotionError, PlanningError, TaskSpecError, TimingError, VkcError

ENCODINGS = ("vkc", "conventional")
MOTIONS = ("rrt", "trajopt")
OUTPUT_FILES = ("plan.json", "trajectory.json", "trajectory.csv", "summary.json")


# ---------------------------------------------------------------------------------------- options
@dataclass
class PipelineOptions:
    """Options of :func:`run_task`.

    Attributes:
        encoding: ``"vkc"`` (pick-vkc / place-vkc / goto-vkc) or ``"conventional"`` (move, pick,
            place, open, close with pre-sampled base poses).
        planner: task planner (default: :data:`vkc_up.DEFAULT_PLANNER`).
        plan_timeout_s: task-planner time budget, s.
        motion: ``"rrt"`` (OMPL RRT-Connect, closed-chain continuation for articulated objects) or
            ``"trajopt"`` (the optimisation-based planner, when the motion layer offers it).
        timing: ``"toppra"`` (velocity + acceleration limits) or ``"ruckig"`` (jerk-limited).
        rate_hz: control rate of the timed trajectories, Hz.
        seed: seed of ``numpy.random.default_rng`` for everything random in the motion layer.
        phase_budget_s: motion-planning budget of one attempt of one action, s.
        attempts: tries per action (the authors' ``nruns`` is 5); a failed attempt leaves the
            scene unchanged, the next draws new IK seeds and samples.
        budget_growth: attempt k of an action gets ``phase_budget_s * budget_growth ** (k - 1)``.
        joint_goal_tolerance: an articulated place (door, drawer) whose closed-chain motion stops
            short of the goal value but within this distance (rad or m; the authors' joint-goal
            tolerance is 0.05) is planned to the value reached and counts as done, with a note
            in its record saying by how much it fell short. 0 disables it.
        motion_options: full :class:`~vkc_up.motion.actions.MotionOptions` (overrides
            ``phase_budget_s``; ``strict`` is always off in the pipeline).
        acceleration: acceleration bound of joints whose URDF gives none (arm, object joints), rad/s^2
            or m/s^2 (the base uses :class:`~vkc_up.timing.BaseLimitSettings`).
        jerk: jerk bound of joints whose URDF gives none.
        position_tolerance: how far (rad / m) a timed trajectory may pass a joint's position limit
            (planned paths may end exactly on a limit, e.g. a wrist at +-pi, and the spline through
            them overshoots by ~1e-6).
        world_margin: the motion worlds' collision margin (m; see
            :class:`~vkc_up.motion.world.WorldOptions`): -1 um counts contacts shallower than a
            micrometre as touching, not colliding (an object resting exactly on a table reads
            +3e-17 m before it is picked and -2e-11 m once it hangs from the chain).
        replay: replay every timed segment in the execution world and report collisions.
        replay_tolerance: penetration depth (m) below which a contact met in the replay is not
            counted: the timed spline passes within a fraction of a millimetre of the waypoint
            polyline the planner checked, so a path that grazes an obstacle at 0 m clearance may
            touch it by ~0.1 mm in between.
        render: render the animation.
        animation: file name of the animation in the output folder (``.gif`` or ``.mp4``).
        fps: frame rate of the animation.
        frame_dt: trajectory time between two frames, s (the animation is a time-lapse when
            ``frame_dt * fps > 1``); capped by ``max_frames_per_action``.
        max_frames_per_action: most frames rendered per action.
        hold_frames: frames repeated at the end of each action (and of the run).
        width, height: animation size in pixels.
        camera: a fixed :class:`~vkc_up.viz.animation.CameraOptions`; None frames the scene
            automatically (see :func:`auto_camera`).
        follow: with the automatic camera, how far the look-at point moves from the scene's centre
            toward the robot's end effector (0 = fixed overview, 1 = follows the gripper).
        backtracks: when an action fails right after a pick, how often the pick is re-planned
            (another grasp configuration) before the action counts as failed.
        stop_on_failure: stop at the first action whose timing or replay fails.
        progress: called with each finished :class:`ActionRecord` (the CLI prints a line).
        motion_progress: called with each record when its motion is planned (before timing).
    """

    encoding: str = "vkc"
    planner: str | None = None
    plan_timeout_s: float = 120.0
    motion: str = "rrt"
    timing: str = "toppra"
    rate_hz: float = 50.0
    seed: int = 0
    phase_budget_s: float = 10.0
    attempts: int = 3
    budget_growth: float = 1.5
    joint_goal_tolerance: float = 0.05
    motion_options: Any = None
    acceleration: float = 2.0
    jerk: float = 20.0
    position_tolerance: float = 1e-4
    world_margin: float = -1e-6
    replay: bool = True
    replay_tolerance: float = 1e-3
    render: bool = True
    animation: str = "demo.gif"
    fps: float = 10.0
    frame_dt: float = 0.5
    max_frames_per_action: int = 14
    hold_frames: int = 2
    width: int = 480
    height: int = 360
    camera: Any = None
    follow: float = 0.4
    backtracks: int = 2
    stop_on_failure: bool = True
    progress: Callable[["ActionRecord"], None] | None = None
    motion_progress: Callable[["ActionRecord"], None] | None = None

    def check(self) -> None:
        """Raise :class:`~vkc_up.errors.VkcError` naming the first bad option."""
        from vkc_up.timing import METHODS

        if self.encoding not in ENCODINGS:
            raise TaskSpecError(f"unknown encoding {self.encoding!r}; expected one of {', '.join(ENCODINGS)}")
        if self.motion not in MOTIONS:
            raise MotionError(f"unknown motion planner {self.motion!r}; expected one of {', '.join(MOTIONS)}")
        if self.timing not in METHODS:
            raise TimingError(f"unknown timing method {self.timing!r}; expected one of {', '.join(METHODS)}")
        for name in ("rate_hz", "phase_budget_s", "plan_timeout_s", "acceleration", "jerk", "fps",
                     "frame_dt", "budget_growth"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise VkcError(f"option {name} must be a finite number > 0, got {v!r}")
        if not isinstance(self.backtracks, int) or self.backtracks < 0:
            raise VkcError(f"option backtracks must be a whole number >= 0, got {self.backtracks!r}")
        if not isinstance(self.attempts, int) or self.attempts < 1:
            raise VkcError(f"option attempts must be a whole number >= 1, got {self.attempts!r}")
        if self.render and Path(self.animation).suffix.lower() not in (".gif", ".mp4"):
            raise VkcError(f"animation {self.animation!r}: use a .gif or .mp4 file name")
        if self.render and Path(self.animation).name != self.animation:
            raise VkcError(f"animation {self.animation!r}: give a file name, not a path "
                           "(it is written into the output folder)")


# ---------------------------------------------------------------------------------------- results
@dataclass
class ActionRecord:
    """What happened to one plan action.

    Attributes:
        index: 1-based position in the plan.
        action: the PDDL action string.
        status: ``ok``, ``failed`` (motion, timing or replay), ``skipped`` (after a failure), or
            ``planned`` while its motion is planned but not yet timed and replayed.
        stage: where it failed: ``motion``, ``timing``, ``replay`` ("" if ok or skipped).
        reason: why it failed.
        kind: the motion layer's action kind (``pick``, ``place-rigid``, ``move-base``, ...).
        attempts: motion attempts made.
        motion_time_s: wall time of motion planning (all attempts), s.
        base_cost: L1 length of the base's (x, y) path, m.
        arm_cost: L1 joint-space length of the arm path, rad.
        n_waypoints: waypoints of the geometric path.
        duration_s: duration of the timed trajectory, s.
        timing_time_s: wall time of the time parameterisation, s.
        verified: the timed trajectory passed :func:`vkc_up.timing.verify`.
        replay_states: states checked in the replay.
        replay_collisions: colliding states met in the replay.
        first_collision: the first colliding state ("" if none).
        sync_error: largest disagreement between planning and execution worlds after the action
            (robot joints, rad/m, and object positions, m).
        max_grasp_error: closed-chain motions: (m, rad) deviation of the object's base.
        backtracks: times the pick before this action was re-planned because this action failed.
        closed_chain_checked: the timed trajectory was verified to keep the articulated object's
            base at its pose (5 mm / 0.05 rad, :func:`vkc_up.timing.replay.grasp_error_hook`).
        note: what the record does not cover (e.g. a phase of a conventional action not replayed).
    """

    index: int
    action: str
    status: str = "skipped"
    stage: str = ""
    reason: str = ""
    kind: str = ""
    attempts: int = 0
    motion_time_s: float = 0.0
    base_cost: float = 0.0
    arm_cost: float = 0.0
    n_waypoints: int = 0
    duration_s: float = 0.0
    timing_time_s: float = 0.0
    verified: bool = False
    replay_states: int = 0
    replay_collisions: int = 0
    first_collision: str = ""
    sync_error: float = 0.0
    max_grasp_error: list[float] | None = None
    backtracks: int = 0
    closed_chain_checked: bool = False
    note: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)

    def line(self) -> str:
        """One progress line: ``[ 3/10] ok      3.2 s  (place-vkc ...)  base 1.20 m  arm 2.31 rad``."""
        head = f"{self.status:<7} {self.motion_time_s + self.timing_time_s:6.1f} s  {self.action}"
        if self.ok:
            return (f"{head}  base {self.base_cost:.2f} m, arm {self.arm_cost:.2f} rad, "
                    f"{self.duration_s:.1f} s of motion")
        if self.status == "failed":
            return f"{head}  FAILED ({self.stage}): {self.reason}"
        return head


@dataclass
class TaskRun:
    """The outcome of :func:`run_task`.

    Attributes:
        task: task name.
        options: the :class:`PipelineOptions` used.
        plan: the :class:`~vkc_up.planners.result.PlanResult`.
        actions: one :class:`ActionRecord` per plan action.
        success: every action succeeded (motion, timing and collision-free replay).
        reason: the first failure ("" on success).
        outputs: output name -> path (``plan``, ``trajectory_json``, ``trajectory_csv``,
            ``summary``, ``animation``).
        times: wall times of the stages, s (``plan``, ``motion``, ``timing``, ``replay``, ``render``,
            ``total``).
        trajectory_duration_s: total duration of the timed trajectories, s.
        segments: the :class:`~vkc_up.timing.TimedSegment` of every successful action.
    """

    task: str
    options: PipelineOptions
    plan: Any
    actions: list[ActionRecord] = field(default_factory=list)
    success: bool = False
    reason: str = ""
    outputs: dict[str, str] = field(default_factory=dict)
    times: dict[str, float] = field(default_factory=dict)
    trajectory_duration_s: float = 0.0
    segments: list = field(default_factory=list, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """The content of ``summary.json``."""
        o = self.options
        return {
            "format": "vkc_up.summary/1",
            "task": self.task, "encoding": o.encoding,
            "planner": self.plan.planner if self.plan is not None else o.planner,
            "motion": o.motion, "timing": o.timing, "seed": o.seed,
            "success": self.success, "reason": self.reason,
            "n_actions": len(self.actions),
            "n_succeeded": sum(a.ok for a in self.actions),
            "base_cost": float(sum(a.base_cost for a in self.actions)),
            "arm_cost": float(sum(a.arm_cost for a in self.actions)),
            "trajectory_duration_s": self.trajectory_duration_s,
            "times_s": dict(self.times),
            "actions": [a.to_dict() for a in self.actions],
            "outputs": dict(self.outputs),
        }


# ---------------------------------------------------------------------------------------- checks
def resolve_task(task, objects: int | None = None, seed: int = 0):
    """A :class:`~vkc_up.scene.TaskSpec` from a spec, a generator name or a YAML path.

    Raises:
        TaskSpecError: unknown name, bad file, or a model file that does not exist.
    """
    from vkc_up.domains import get_task
    from vkc_up.scene import TaskSpec

    spec = task if isinstance(task, TaskSpec) else get_task(task, objects=objects, seed=seed)
    check_models(spec)
    return spec


def check_models(task) -> None:
    """The task against its models: files exist and load, generator parameters are valid, grasp links
    and joints exist (:func:`vkc_up.scene.model_checks.check_models`).

    Raises:
        TaskSpecError: naming the object / obstacle and what is wrong.
    """
    from vkc_up.scene.model_checks import check_models as check_against_models

    check_against_models(task)


def check_output_dir(out: str | os.PathLike, create: bool = False) -> Path:
    """Check that ``out`` can be created (if missing) and written; create it only if ``create``.

    Raises:
        VkcError: ``out`` is a file, or it (or its nearest existing parent folder) is not writable.
    """
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise VkcError(f"output folder {p} is a file, not a folder")
    probe_dir = p
    while not probe_dir.exists():
        if probe_dir.parent == probe_dir:
            break
        probe_dir = probe_dir.parent
    if probe_dir.exists() and not probe_dir.is_dir():
        raise VkcError(f"output folder {p} cannot be created: {probe_dir} is a file")
    try:
        fd, probe = tempfile.mkstemp(prefix=".vkc_up_probe_", dir=probe_dir)
        os.close(fd)
        os.unlink(probe)
        if create:
            p.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise VkcError(f"output folder {p} cannot be written: {err.strerror or err}") from None
    return p


# ---------------------------------------------------------------------------------------- camera
def scene_bounds(task) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned (xy) bounds of the obstacles, objects, places and robot start of a task."""
    pts = [(task.robot.base.x, task.robot.base.y)]
    for ob in task.obstacles:
        x, y = ob.pose.xyz[0], ob.pose.xyz[1]
        if ob.box is not None:
            hx, hy = ob.box[0] / 2, ob.box[1] / 2
        else:
            hx = float(ob.params.get("width", 1.0)) / 2
            hy = float(ob.params.get("depth", 1.0)) / 2
        r = math.hypot(hx, hy)
        pts += [(x - r, y - r), (x + r, y + r)]
    for o in task.objects:
        if o.pose is not None:
            pts.append(tuple(o.pose.xyz[:2]))
    for p in task.places:
        pts.append(tuple(p.pose.xyz[:2]))
    a = np.asarray(pts, float)
    return a.min(axis=0), a.max(axis=0)


def auto_camera(task, width: int = 480, height: int = 360, yaw: float = 150.0, pitch: float = -45.0):
    """A camera that frames the whole scene: looking at the centre of its bounds, 45 degrees down,
    from the (+x, +y) side by default (PyBullet yaw 150: in the arena this looks past the cabinet's
    open front and sees under the far table from behind), far enough for the larger side to fit
    the field of view (walls of a room may be cut)."""
    from vkc_up.viz.animation import CameraOptions

    lo, hi = scene_bounds(task)
    c = (lo + hi) / 2
    extent = float(max(hi - lo))
    extent = min(extent, 12.0)
    dist = max(4.5, 0.55 * extent / math.tan(math.radians(30.0)) * 0.9)
    return CameraOptions(width=width, height=height, target=(float(c[0]), float(c[1]), 0.3),
                         distance=dist, yaw=yaw, pitch=pitch)


# ---------------------------------------------------------------------------------------- pipeline
@dataclass
class Prepared:
    """A task checked and planned, ready for :func:`execute` (see :func:`prepare`)."""

    task: Any
    options: PipelineOptions
    plan: Any
    out: Path | None
    plan_time_s: float
    session: Any = None


def prepare(task, options: PipelineOptions | None = None, out: str | os.PathLike | None = None, *,
            objects: int | None = None, task_seed: int = 0) -> Prepared:
    """Check everything and plan: the quick part of :func:`run_task`, which raises on bad input.

    Raises:
        TaskSpecError / MotionError / TimingError / VkcError: bad task, model, option or folder.
        PlanningError: the planner finds no plan (the goal cannot be reached in this scene).
    """
    import vkc_up

    opts = options or PipelineOptions()
    opts.check()
    spec = resolve_task(task, objects=objects, seed=task_seed)
    out_dir = check_output_dir(out) if out is not None else None  # checked, created after planning
    t0 = time.perf_counter()
    res = vkc_up.plan(spec, encoding=opts.encoding, planner=opts.planner or vkc_up.DEFAULT_PLANNER,
                      timeout_s=opts.plan_timeout_s)
    if not res.solved:
        why = f": {res.message}" if res.message else ""
        raise PlanningError(f"task {spec.name!r} ({opts.encoding} encoding): no plan reaches the goal "
                            f"({res.status}{why})")
    plan_time = time.perf_counter() - t0
    from vkc_up.motion.session import MotionSession

    try:  # every model loads (a malformed URDF is found here, not after minutes of planning)
        session = MotionSession(spec, world_options=world_options(opts))
    except (VkcError, OSError) as err:
        raise MotionError(f"task {spec.name!r}: the scene cannot be built: {err}") from None
    if out_dir is not None:
        try:
            check_output_dir(out_dir, create=True)
        except VkcError:
            session.close()
            raise
    return Prepared(spec, opts, res, out_dir, plan_time, session)


def run_task(task, encoding: str = "vkc", motion: str = "rrt", timing: str = "toppra", seed: int = 0,
             out: str | os.PathLike | None = None, *, objects: int | None = None,
             options: PipelineOptions | None = None, **option_overrides) -> TaskRun:
    """Plan a task and execute it: motion per action, timing, replay, outputs.

    Args:
        task: a :class:`~vkc_up.scene.TaskSpec`, a generator name (``arena``, ``drawer``, ``door``,
            ``rearrange``) or a YAML path.
        encoding: ``vkc`` or ``conventional``.
        motion: ``rrt`` or ``trajopt``.
        timing: ``toppra`` or ``ruckig``.
        seed: random seed of the motion layer (and of the ``rearrange`` generator).
        out: output folder (None: nothing is written, the result is returned only).
        objects: number of objects (``rearrange``).
        options: full :class:`PipelineOptions` (its encoding / motion / timing / seed are replaced
            by the arguments above).
        **option_overrides: any other :class:`PipelineOptions` field.

    Returns:
        The :class:`TaskRun`; ``success`` is False if an action failed (see its records).

    Raises:
        VkcError: bad input, found before any motion planning (nothing is written then).
        PlanningError: no task plan.
    """
    from dataclasses import replace

    opts = replace(options or PipelineOptions(), encoding=encoding, motion=motion, timing=timing,
                   seed=seed, **option_overrides)
    prep = prepare(task, opts, out, objects=objects, task_seed=seed)
    return execute(prep)


def _motion_options(opts: PipelineOptions):
    from dataclasses import replace

    from vkc_up.motion.actions import MotionOptions

    mo = replace(opts.motion_options) if opts.motion_options is not None else \
        MotionOptions(phase_budget_s=opts.phase_budget_s)
    mo.strict = False
    return mo


def make_action_runner(session, opts: PipelineOptions, motion_options=None):
    """The motion layer's action runner for ``opts.motion`` (``rrt`` or ``trajopt``)."""
    from vkc_up.motion.trajopt.backend import make_runner

    mo = motion_options if motion_options is not None else _motion_options(opts)
    return make_runner(session, opts.motion, mo, seed=opts.seed)


def world_options(opts: PipelineOptions, execution: bool = False):
    """The :class:`~vkc_up.motion.world.WorldOptions` of the pipeline's worlds.

    The execution world (``execution=True``) extends the depth to which pairs overlapping at the
    start (a door frame set into its wall) may overlap by ``replay_tolerance``, as it does for
    every other pair: the timed spline between two closed-chain waypoints may let the frame move
    by a fraction of a millimetre."""
    from vkc_up.motion.world import WorldOptions

    d = WorldOptions()
    touch = d.touch_tolerance + (opts.replay_tolerance if execution else 0.0)
    return WorldOptions(margin=opts.world_margin, touch_tolerance=touch)


def _limits(session, names: Sequence[str], opts: PipelineOptions):
    from vkc_up.timing import LimitDefaults, build_limits

    return build_limits(list(names), urdf=session.vkc.limits(), base_joints=session.base_joints,
                        defaults=LimitDefaults(acceleration=opts.acceleration, jerk=opts.jerk))


class _Executor:
    """Mirrors the planned actions in the execution world: timing, replay, frames, chain changes."""

    def __init__(self, task, opts: PipelineOptions) -> None:
        from vkc_up.motion.session import MotionSession

        self.task = task
        self.opts = opts
        self.session = MotionSession(task, world_options=world_options(opts, execution=True))
        self.recorder = None
        if opts.render:
            from vkc_up.viz.animation import AnimationRecorder

            self.camera = opts.camera or auto_camera(task, opts.width, opts.height)
            self._add_floor()
            self.recorder = AnimationRecorder(self.session.world.cid, self.camera)
            self._centre = np.asarray(self.camera.target, float)
            self._target = None

    def _add_floor(self) -> None:
        """A visual-only floor (no collision shape: the world's checks never see it)."""
        import pybullet as pb

        cid = self.session.world.cid
        lo, hi = scene_bounds(self.task)
        c = (lo + hi) / 2
        half = [float((hi - lo)[0]) / 2 + 3, float((hi - lo)[1]) / 2 + 3, 0.005]
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.82, 0.82, 0.78, 1],
                                   physicsClientId=cid)
        pb.createMultiBody(baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis,
                           basePosition=[float(c[0]), float(c[1]), -0.006], physicsClientId=cid)

    # ------------------------------------------------------------------ frames
    def capture(self, caption: str, n: int = 1) -> None:
        if self.recorder is None:
            return
        if self.opts.camera is None and self.opts.follow > 0:
            s = self.session
            ee, _ = s.world.link_pose(s.body, s.ee_link)
            want = (1 - self.opts.follow) * self._centre + self.opts.follow * np.asarray(ee, float)
            prev = self._target if self._target is not None else want
            tgt = prev + 0.5 * (want - prev)  # smoothed: no jumps between actions
            self._target = tgt
            self.recorder.camera.target = (float(tgt[0]), float(tgt[1]), 0.4)
        self.recorder.capture(caption)
        for _ in range(n - 1):
            self.recorder.frames.append(self.recorder.frames[-1])

    def frames_of(self, traj, caption: str) -> None:
        if self.recorder is None:
            return
        s = self.session
        n = int(min(self.opts.max_frames_per_action, max(2, math.ceil(traj.duration / self.opts.frame_dt))))
        ts = np.linspace(0.0, traj.duration, n)
        q, *_ = traj.evaluate(ts)
        for row in q:
            s.world.set_q_array(s.body, list(traj.joint_names), row)
            self.capture(caption)
        self.capture(caption, self.opts.hold_frames)

    # ------------------------------------------------------------------ one action
    def run_segment(self, rec: ActionRecord, res, caption: str):
        """Timing, replay and chain mirroring of a successful motion result; returns the segment."""
        from vkc_up.timing import PathOptions, TimedSegment, VerificationOptions, parameterize
        from vkc_up.timing.replay import ReplayOptions, grasp_error_hook, replay

        s = self.session
        names = list(res.joint_names)
        held_after = list(res.state_after.held) if res.state_after is not None else list(s.vkc.attached)
        missing = [n for n in names if n not in s.vkc.joint_names]
        # an action whose path runs on a chain holding an object the execution world has not
        # attached yet (the conventional open / close: reach + operate in one result)
        during = [o.name for o in self.task.objects if o.joint in missing]
        if during:
            rec.note = ("the conventional action returns its operate phase only: the reach to the "
                        "handle before it was planned and checked but is not timed or replayed")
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
        # timing
        t0 = time.perf_counter()
        try:
            limits = _limits(s, names, self.opts)
            tol = self.opts.position_tolerance
            hook, vopts = None, VerificationOptions(position_tol=tol)
            tip = res.details.get("tip_link")
            if tip and s.vkc.attached and s.object_spec(s.vkc.attached[-1]).kind == "articulated":
                # closed chain (Eq. 3): the object's base must stay put along the *timed* trajectory
                pose = res.details.get("tip_pose")
                hook = grasp_error_hook(s.world, "vkc", tip, tuple(pose) if pose else None)
                vopts = VerificationOptions(position_tol=tol, closed_chain_tolerance=1.0)
            traj = parameterize(res.path, names, limits, method=self.opts.timing, rate_hz=self.opts.rate_hz,
                                path_options=PathOptions(position_tolerance=tol),
                                verify_options=vopts, closed_chain=hook)
            rec.closed_chain_checked = hook is not None
        except TimingError as err:
            rec.timing_time_s = time.perf_counter() - t0
            rec.stage, rec.reason = "timing", str(err)
            return None
        rec.timing_time_s = time.perf_counter() - t0
        rec.duration_s = float(traj.duration)
        rec.verified = bool(getattr(traj.report, "ok", False))
        seg = TimedSegment(rec.action, traj, attached=tuple(s.vkc.attached))
        # replay (collision report) and frames
        if self.opts.replay:
            t1 = time.perf_counter()
            rep = replay(s.world, "vkc", traj,
                         options=ReplayOptions(max_reported=3, margin=-self.opts.replay_tolerance))
            self.replay_time += time.perf_counter() - t1
            rec.replay_states = rep.states_checked
            rec.replay_collisions = rep.colliding_states
            if not rep.ok:
                rec.first_collision = rep.summary()
        t2 = time.perf_counter()
        self.frames_of(traj, caption)
        self.render_time += time.perf_counter() - t2
        # end state and chain changes
        s.set_q(dict(zip(names, traj.q[-1])))
        for name in list(s.vkc.attached):
            if name not in held_after:
                s.detach(name)
        for name in held_after:
            if name not in s.vkc.attached:
                s.attach(name)
        if res.state_after is not None:
            rec.sync_error = state_error(res.state_after, s.state())
        return seg

    replay_time = 0.0
    render_time = 0.0

    def close(self) -> None:
        self.session.close()


def state_error(a, b) -> float:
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


def sync_error(a, b) -> float:
    """Largest disagreement between two sessions: robot joints and object positions."""
    qa, qb = a.vkc.q, b.vkc.q
    err = max(abs(qa[n] - qb[n]) for n in a.robot_joints)
    if list(a.vkc.attached) != list(b.vkc.attached):
        return float("inf")
    for o in a.task.objects:
        pa = a.vkc.object_pose(o.name)[:3, 3]
        pb_ = b.vkc.object_pose(o.name)[:3, 3]
        err = max(err, float(np.max(np.abs(pa - pb_))))
    return float(err)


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
    out without the base hitting the table behind it), up to ``opts.backtracks`` times per action.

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
        res = _plan_action(runner, rec, opts.attempts, nxt, opts.budget_growth,
                           opts.joint_goal_tolerance)
        back = 0
        while res is None and k > 0 and back < opts.backtracks and records[k - 1].kind in _PICK_KINDS:
            back += 1
            prev, prev_res = records[k - 1], results[-1]
            picked = [o for o in prev_res.state_after.held if o not in snaps[-1][2]]
            _undo_pick(session, snaps[-1], picked[0] if picked else "")
            again = _plan_action(runner, prev, 1, rec.action)
            if again is None:  # the pick itself no longer works here: keep the first one
                res = None
                prev_res2 = _plan_action(runner, prev, opts.attempts, rec.action, opts.budget_growth)
                if prev_res2 is None:
                    break
                again = prev_res2
            results[-1] = again
            prev.base_cost, prev.arm_cost = float(again.base_cost), float(again.arm_cost)
            prev.n_waypoints = int(len(again.path))
            snap = _snapshot(session)
            res = _plan_action(runner, rec, opts.attempts, nxt, opts.budget_growth,
                           opts.joint_goal_tolerance)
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


def execute(prep: Prepared) -> TaskRun:
    """Run motion, timing, replay and outputs for a :class:`Prepared` task (see :func:`run_task`).

    Motion is planned for the whole plan first (:func:`plan_motions`, which may re-plan a pick when
    the action after it fails), then every planned path is timed, replayed and rendered in the
    execution world, in order.
    """
    from vkc_up.motion.session import MotionSession

    opts = prep.options
    t_start = time.perf_counter()
    run = TaskRun(prep.task.name, opts, prep.plan)
    run.actions = [ActionRecord(i + 1, a) for i, a in enumerate(prep.plan.plan)]
    mo = _motion_options(opts)
    planning = prep.session if prep.session is not None else \
        MotionSession(prep.task, world_options=world_options(opts))
    prep.session = None  # closed below, a Prepared runs once
    executor = None
    t_timing = 0.0
    try:
        executor = _Executor(prep.task, opts)
        runner = make_action_runner(planning, opts, mo)
        results = plan_motions(runner, run.actions, opts, opts.motion_progress)
        t_motion = sum(r.motion_time_s for r in run.actions)
        # the planning session is at the end state now; the executor replays from the start
        executor.capture(f"{prep.task.name}: start", opts.hold_frames)
        for k, rec in enumerate(run.actions):
            if k >= len(results):  # the action whose motion failed (or none: all ran)
                if rec.status == "failed" and opts.progress is not None:
                    opts.progress(rec)
                break
            res = results[k]
            caption = f"{rec.index}/{len(run.actions)} {rec.action}"
            seg = executor.run_segment(rec, res, caption)
            t_timing += rec.timing_time_s
            if seg is None:
                rec.status = "failed"
            elif rec.replay_collisions:
                rec.status, rec.stage, rec.reason = "failed", "replay", rec.first_collision
                run.segments.append(seg)
            elif rec.sync_error > 1e-3:
                rec.status, rec.stage = "failed", "replay"
                rec.reason = (f"the execution world ends the action {rec.sync_error:.4f} away from "
                              "the planned state")
                run.segments.append(seg)
            else:
                rec.status, rec.reason = "ok", ""
                run.segments.append(seg)
            if opts.progress is not None:
                opts.progress(rec)
            if not rec.ok and opts.stop_on_failure:
                break
        for rec in run.actions:
            if rec.status == "planned":
                rec.status = "skipped"
        done = [r for r in run.actions if r.ok]
        if len(done) == len(results) and len(results) == len(run.actions):
            err = sync_error(planning, executor.session)
            if err > 1e-3:
                last = run.actions[-1]
                last.status, last.stage = "failed", "replay"
                last.reason = (f"the execution world ends {err:.4f} away from the planned end state")
        failed = [r for r in run.actions if r.status == "failed"]
        run.success = not failed and all(r.ok for r in run.actions)
        run.reason = "" if run.success else (
            f"action {failed[0].index} {failed[0].action} failed ({failed[0].stage}): {failed[0].reason}"
            if failed else "not every action ran")
        if executor.recorder is not None:
            tail = "done" if run.success else f"FAILED at action {failed[0].index}" if failed else "stopped"
            executor.capture(f"{prep.task.name}: {tail}", max(3, 2 * opts.hold_frames))
        run.trajectory_duration_s = float(sum(seg.trajectory.duration for seg in run.segments))
        run.times = {"plan": prep.plan_time_s, "motion": t_motion, "timing": t_timing,
                     "replay": executor.replay_time, "render": executor.render_time}
        if prep.out is not None:
            t_w = time.perf_counter()
            write_outputs(run, prep, executor)
            run.times["render"] += time.perf_counter() - t_w
        run.times["total"] = prep.plan_time_s + (time.perf_counter() - t_start)
        if prep.out is not None:
            _write_json(prep.out / "summary.json", run.to_dict())
        return run
    finally:
        planning.close()
        if executor is not None:
            executor.close()


def _write_json(path: Path, obj: Any) -> Path:
    """Write JSON atomically (temporary file in the same folder, then rename)."""
    return write_text_atomic(path, json.dumps(obj, indent=2, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_outputs(run: TaskRun, prep: Prepared, executor) -> None:
    """plan.json, trajectory.json / .csv (if any segment), the animation; fills ``run.outputs``.
    ``summary.json`` is written last by :func:`execute`."""
    from vkc_up.timing import write_trajectory

    out = prep.out
    plan = prep.plan.to_dict() | {"task": prep.task.name, "encoding": prep.options.encoding}
    run.outputs["plan"] = str(_write_json(out / "plan.json", plan))
    if run.segments:
        meta = {"task": prep.task.name, "encoding": prep.options.encoding, "motion": prep.options.motion,
                "timing": prep.options.timing, "seed": prep.options.seed, "success": run.success}
        pj, pc = write_trajectory(out, run.segments, metadata=meta)
        run.outputs["trajectory_json"], run.outputs["trajectory_csv"] = str(pj), str(pc)
    if executor.recorder is not None and executor.recorder.frames:
        path = executor.recorder.write(out / prep.options.animation, fps=prep.options.fps)
        run.outputs["animation"] = str(path)
    run.outputs["summary"] = str(out / "summary.json")
