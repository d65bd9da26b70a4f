"""Options of :func:`~vkc_up.pipeline.run_task`, one group per stage of the pipeline.

:class:`PipelineOptions` holds the task-planning options and one immutable group for each later
stage: :class:`MotionStage` (motion planning per action), :class:`TimingStage` (time
parameterisation), :class:`ReplayStage` (the collision-checked replay in the execution world),
:class:`RenderStage` (the animation) and :class:`RecordStage` (the recording ``vkc-up view`` plays).
:meth:`PipelineOptions.with_overrides` maps the flat keyword names that
:func:`~vkc_up.pipeline.run_task` accepts (``evaluations=30_000``, ``render=False``) onto the groups.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from vkc_up.domains import ENCODINGS
from vkc_up.errors import MotionError, TaskSpecError, TimingError, VkcError
from vkc_up.motion.budget import MotionBudget
from vkc_up.motion.plan_options import PlanExecutionOptions

if TYPE_CHECKING:
    from vkc_up.motion.options import MotionOptions
    from vkc_up.pipeline.records import ActionRecord
    from vkc_up.viz.animation import CameraOptions


def _positive(name: str, v: Any) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise VkcError(f"option {name} must be a finite number > 0, got {v!r}")


def _non_negative(name: str, v: Any) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise VkcError(f"option {name} must be a finite number >= 0, got {v!r}")


def _whole(name: str, v: Any, least: int) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or v < least:
        raise VkcError(f"option {name} must be a whole number >= {least}, got {v!r}")


@dataclass(frozen=True)
class MotionStage:
    """Motion planning of every plan action.

    Attributes:
        backend: ``"rrt"`` (OMPL RRT-Connect, closed-chain continuation for articulated objects) or
            ``"trajopt"`` (the optimisation-based planner).
        budget: the :class:`~vkc_up.motion.budget.MotionBudget`: evaluations per attempt of one
            action (collision checks, IK iterations, trajopt collision queries; a count, so that a
            seed decides the run), attempts, their growth, pick backtracks and the wall-clock cap
            of the whole motion planning (status ``timeout``). Its fields are also flat names
            (``evaluations=30_000``, ``attempts=5``, ``time_limit_s=120``).
        joint_goal_tolerance: an articulated place (door, drawer) whose closed-chain motion stops
            short of the goal value but within this distance (rad or m; the authors' joint-goal
            tolerance is 0.05) is planned to the value reached and counts as done, with a note
            in its record saying by how much it fell short. 0 disables it.
        world_margin: the motion worlds' collision margin (m; see
            :class:`~vkc_up.motion.world.WorldOptions`): -1 um counts contacts shallower than a
            micrometre as touching, not colliding (an object resting exactly on a table reads
            +3e-17 m before it is picked and -2e-11 m once it hangs from the chain).
        options: full :class:`~vkc_up.motion.options.MotionOptions` (its ``budget`` is replaced
            by this stage's; ``strict`` is always off in the pipeline, which records a failed
            action instead of raising).
    """

    backend: str = "rrt"
    budget: MotionBudget = field(default_factory=MotionBudget)
    joint_goal_tolerance: float = PlanExecutionOptions.joint_goal_tolerance
    world_margin: float = -1e-6
    options: MotionOptions | None = None

    def check(self) -> None:
        """Raise a :class:`~vkc_up.errors.VkcError` naming the first bad field."""
        from vkc_up.motion.options import MotionOptions
        from vkc_up.motion.backends import MOTION_BACKENDS

        if self.backend not in MOTION_BACKENDS:
            raise MotionError(f"unknown motion planner {self.backend!r}; expected one of "
                              f"{', '.join(MOTION_BACKENDS)}")
        if not isinstance(self.budget, MotionBudget):
            raise VkcError(f"option motion.budget must be a MotionBudget, got {self.budget!r}")
        _non_negative("motion.joint_goal_tolerance", self.joint_goal_tolerance)
        if not isinstance(self.world_margin, (int, float)) or not math.isfinite(self.world_margin):
            raise VkcError(f"option motion.world_margin must be a finite number, got {self.world_margin!r}")
        if self.options is not None and not isinstance(self.options, MotionOptions):
            raise VkcError(f"option motion.options must be a MotionOptions or None, got {self.options!r}")


@dataclass(frozen=True)
class TimingStage:
    """Time parameterisation and verification of every planned path.

    Attributes:
        method: ``"toppra"`` (velocity + acceleration limits) or ``"ruckig"`` (jerk-limited).
        rate_hz: control rate of the timed trajectories, Hz (None: the timing library's
            :data:`~vkc_up.timing.parameterize.DEFAULT_RATE_HZ`, 50 Hz).
        acceleration: acceleration bound of joints that neither the robot file's ``limits`` nor the
            URDF bound (object joints; a robot file without ``limits.default``), rad/s^2 or m/s^2
            (the base uses :class:`~vkc_up.timing.BaseLimitSettings`).
        jerk: jerk bound of those joints.
        position_tolerance: how far (rad / m) a timed trajectory may pass a joint's position limit
            (planned paths may end exactly on a limit, e.g. a wrist at +-pi, and the spline through
            them overshoots by ~1e-6).
    """

    method: str = "toppra"
    rate_hz: float | None = None
    acceleration: float = 2.0
    jerk: float = 20.0
    position_tolerance: float = 1e-4

    def check(self) -> None:
        """Raise a :class:`~vkc_up.errors.VkcError` naming the first bad field."""
        from vkc_up.timing import METHODS

        if self.method not in METHODS:
            raise TimingError(f"unknown timing method {self.method!r}; expected one of {', '.join(METHODS)}")
        for name in ("rate_hz", "acceleration", "jerk") if self.rate_hz is not None else ("acceleration", "jerk"):
            _positive(f"timing.{name}", getattr(self, name))
        _non_negative("timing.position_tolerance", self.position_tolerance)


@dataclass(frozen=True)
class ReplayStage:
    """The replay of every timed segment in the execution world, with a collision report.

    Attributes:
        enabled: replay every timed segment and report collisions.
        tolerance: penetration depth (m) below which a contact met in the replay is not counted:
            the timed spline passes within a fraction of a millimetre of the waypoint polyline the
            planner checked, so a path that grazes an obstacle at 0 m clearance may touch it by
            ~0.1 mm in between.
    """

    enabled: bool = True
    tolerance: float = 1e-3

    def check(self) -> None:
        """Raise a :class:`~vkc_up.errors.VkcError` naming the first bad field."""
        _non_negative("replay.tolerance", self.tolerance)


@dataclass(frozen=True)
class RenderStage:
    """The animation rendered from the execution world.

    Attributes:
        enabled: render the animation.
        animation: file name of the animation in the output folder (``.gif`` or ``.mp4``).
        fps: frame rate of the animation.
        frame_dt: trajectory time between two frames, s (the animation is a time-lapse when
            ``frame_dt * fps > 1``); capped by ``max_frames_per_action``.
        max_frames_per_action: most frames rendered per action.
        hold_frames: frames repeated at the end of each action (and of the run).
        width, height: animation size in pixels.
        camera: a fixed :class:`~vkc_up.viz.animation.CameraOptions`; None frames the scene
            automatically (see :func:`vkc_up.viz.scene_view.auto_camera`).
        follow: with the automatic camera, how far the look-at point moves from the scene's centre
            toward the robot (0 = fixed overview, 1 = follows the robot); a following camera also
            swings round what would hide the robot (:class:`~vkc_up.viz.scene_view.TaskFilm`).
    """

    enabled: bool = True
    animation: str = "demo.gif"
    fps: float = 10.0
    frame_dt: float = 0.75
    max_frames_per_action: int = 14
    hold_frames: int = 2
    width: int = 480
    height: int = 360
    camera: CameraOptions | None = None
    follow: float = 0.8

    def check(self) -> None:
        """Raise a :class:`~vkc_up.errors.VkcError` naming the first bad field (none if disabled)."""
        if not self.enabled:
            return
        from vkc_up.viz.animation import CameraOptions

        _positive("render.fps", self.fps)
        _positive("render.frame_dt", self.frame_dt)
        _whole("render.max_frames_per_action", self.max_frames_per_action, 1)
        _whole("render.hold_frames", self.hold_frames, 0)
        _whole("render.width", self.width, 16)
        _whole("render.height", self.height, 16)
        if not isinstance(self.follow, (int, float)) or not 0 <= self.follow <= 1:
            raise VkcError(f"option render.follow must be a number in [0, 1], got {self.follow!r}")
        if self.camera is not None and not isinstance(self.camera, CameraOptions):
            raise VkcError(f"option render.camera must be a CameraOptions or None, got {self.camera!r}")
        if Path(self.animation).suffix.lower() not in (".gif", ".mp4"):
            raise VkcError(f"animation {self.animation!r}: use a .gif or .mp4 file name")
        if Path(self.animation).name != self.animation:
            raise VkcError(f"animation {self.animation!r}: give a file name, not a path "
                           "(it is written into the output folder)")


@dataclass(frozen=True)
class RecordStage:
    """The recording of the execution world that ``vkc-up view`` plays (:mod:`vkc_up.viz.recording`).

    Attributes:
        enabled: write the recording (with an output folder).
        recording: its file name in the output folder (``.npz``).
        record_hz: poses sampled per second of trajectory time.
    """

    enabled: bool = True
    recording: str = "recording.npz"
    record_hz: float = 20.0

    def check(self) -> None:
        """Raise a :class:`~vkc_up.errors.VkcError` naming the first bad field (none if disabled)."""
        if not self.enabled:
            return
        _positive("record.record_hz", self.record_hz)
        if Path(self.recording).suffix.lower() != ".npz" or Path(self.recording).name != self.recording:
            raise VkcError(f"recording {self.recording!r}: give a file name ending in .npz, not a path")


#: The option groups: field of :class:`PipelineOptions` -> its class.
STAGES = {"motion": MotionStage, "timing": TimingStage, "replay": ReplayStage, "render": RenderStage,
          "record": RecordStage}

#: Flat names whose group field name alone would be ambiguous or unclear: flat name -> (group, field).
#: Every other group field is known by its own name (``width`` -> ``render.width``), and so is every
#: field of the motion budget (``evaluations`` -> ``motion.budget.evaluations``).
_ALIASES = {
    "motion": ("motion", "backend"),
    "motion_options": ("motion", "options"),
    "timing": ("timing", "method"),
    "replay": ("replay", "enabled"),
    "replay_tolerance": ("replay", "tolerance"),
    "render": ("render", "enabled"),
    "record": ("record", "enabled"),
}


def _flat_names() -> dict[str, tuple[str, str]]:
    names = dict(_ALIASES)
    taken = {f for _, f in _ALIASES.values()}
    for group, cls in STAGES.items():
        for f in fields(cls):
            if (group, f.name) not in _ALIASES.values():
                assert f.name not in names and f.name not in taken, f"flat option name {f.name} is ambiguous"
                names[f.name] = (group, f.name)
    for f in fields(MotionBudget):
        assert f.name not in names, f"flat option name {f.name} is ambiguous"
        names[f.name] = ("motion", f"budget.{f.name}")
    return names


#: Flat option name (a keyword of :func:`~vkc_up.pipeline.run_task`) -> (group, field).
FLAT_OPTIONS = _flat_names()


@dataclass(frozen=True)
class PipelineOptions:
    """Options of :func:`~vkc_up.pipeline.run_task`.

    Attributes:
        encoding: ``"vkc"`` (pick-vkc / place-vkc / goto-vkc) or ``"conventional"`` (move, pick,
            place, open, close with pre-sampled base poses).
        planner: task planner (default: :data:`vkc_up.DEFAULT_PLANNER`).
        plan_timeout_s: task-planner time budget, s.
        seed: seed of ``numpy.random.default_rng`` for everything random in the motion layer.
        motion: motion planning per action (:class:`MotionStage`).
        timing: time parameterisation (:class:`TimingStage`).
        replay: replay with a collision report (:class:`ReplayStage`).
        render: the animation (:class:`RenderStage`).
        record: the recording ``vkc-up view`` plays (:class:`RecordStage`).
        stop_on_failure: stop at the first action whose timing or replay fails.
        execution_process: time, replay and render in a child process, each action as soon as its
            motion is planned, beside the motion planning of the next ones (the same outputs, sooner on
            two cores; :mod:`~vkc_up.pipeline.execution_child`; the run's timed segments then have no
            continuous evaluator). ``vkc-up demo`` sets it.
        progress: called with each finished :class:`~vkc_up.pipeline.records.ActionRecord` (the
            CLI prints a line).
        motion_progress: called with each record when its motion is planned (before timing).
    """

    encoding: str = "vkc"
    planner: str | None = None
    plan_timeout_s: float = 120.0
    seed: int = 0
    motion: MotionStage = field(default_factory=MotionStage)
    timing: TimingStage = field(default_factory=TimingStage)
    replay: ReplayStage = field(default_factory=ReplayStage)
    render: RenderStage = field(default_factory=RenderStage)
    record: RecordStage = field(default_factory=RecordStage)
    stop_on_failure: bool = True
    execution_process: bool = False
    progress: Callable[[ActionRecord], None] | None = None
    motion_progress: Callable[[ActionRecord], None] | None = None

    def check(self) -> None:
        """Raise :class:`~vkc_up.errors.VkcError` (or the area's subclass) naming the first bad option."""
        if self.encoding not in ENCODINGS:
            raise TaskSpecError(f"unknown encoding {self.encoding!r}; expected one of {', '.join(ENCODINGS)}")
        _positive("plan_timeout_s", self.plan_timeout_s)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise VkcError(f"option seed must be a whole number, got {self.seed!r}")
        for name, cls in STAGES.items():
            group = getattr(self, name)
            if not isinstance(group, cls):  # e.g. PipelineOptions(motion="trajopt")
                raise VkcError(f"option {name} must be a {cls.__name__}, got {group!r} (flat names such "
                               f"as {name}=... go to run_task or PipelineOptions.with_overrides)")
            group.check()

    def with_overrides(self, **flat: Any) -> PipelineOptions:
        """A copy with options replaced by name.

        A name is a field of :class:`PipelineOptions` (a group given whole, e.g.
        ``render=RenderStage(width=96)``) or a flat name of a group field (:data:`FLAT_OPTIONS`:
        ``evaluations=30_000``, ``motion="trajopt"``, ``render=False``, ``replay_tolerance=2e-3``).
        Whole groups are applied first, then the flat names.

        Raises:
            VkcError: an unknown name.
        """
        top = {f.name for f in fields(self)}
        whole = {k: v for k, v in flat.items() if k in top and (k not in STAGES or isinstance(v, STAGES[k]))}
        per_group: dict[str, dict[str, Any]] = {}
        for name, value in flat.items():
            if name in whole:
                continue
            if name not in FLAT_OPTIONS:
                known = sorted(top | set(FLAT_OPTIONS))
                near = difflib.get_close_matches(name, known, n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                raise VkcError(f"unknown pipeline option {name!r}{hint}; known: {', '.join(known)}")
            group, key = FLAT_OPTIONS[name]
            per_group.setdefault(group, {})[key] = value
        out = replace(self, **whole)
        groups = {g: _replaced(getattr(out, g), kw) for g, kw in per_group.items()}
        return replace(out, **groups)


def _replaced(group, changes: dict[str, Any]):
    """``group`` with ``changes`` applied; a key ``"sub.field"`` replaces a field of a nested group
    (the motion budget's), which the check of ``group`` then validates."""
    flat = {k: v for k, v in changes.items() if "." not in k}
    nested: dict[str, dict[str, Any]] = {}
    for k, v in changes.items():
        if "." in k:
            sub, name = k.split(".", 1)
            nested.setdefault(sub, {})[name] = v
    out = replace(group, **flat)
    for sub, kw in nested.items():
        out = replace(out, **{sub: replace(getattr(out, sub), **kw)})
    return out
