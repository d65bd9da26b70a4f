"""What the pipeline records: one :class:`ActionRecord` per plan action, one :class:`TaskRun` per run."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from vkc_up.pipeline.options import PipelineOptions

if TYPE_CHECKING:
    from vkc_up.motion.results import RobotState


@dataclass
class ActionRecord:
    """What happened to one plan action.

    Attributes:
        index: 1-based position in the plan.
        action: the PDDL action string.
        status: ``ok``, ``failed`` (motion, timing or replay), ``timeout`` (the motion budget's
            wall-clock cap passed while it was planned), ``skipped`` (after a failure), or
            ``planned`` while its motion is planned but not yet timed and replayed.
        stage: where it failed: ``motion``, ``timing``, ``replay`` ("" if ok or skipped).
        reason: why it failed.
        kind: the motion layer's action kind (``pick``, ``place-rigid``, ``move-base``, ...).
        attempts: motion attempts made.
        evaluations: evaluations the motion planning spent (all attempts; the count its budget
            bounds, see :mod:`vkc_up.motion.budget`).
        motion_time_s: wall time of motion planning (all attempts), s.
        base_cost: L1 length of the base's (x, y) path, m.
        arm_cost: L1 joint-space length of the arm path, rad.
        n_waypoints: waypoints of the geometric path.
        duration_s: duration of the timed trajectory, s.
        timing_time_s: wall time of the time parameterisation, s.
        verified: the timed trajectory passed :func:`vkc_up.timing.verify`.
        replay_states: states checked in the replay.
        replay_collisions: colliding states met in the replay (of each segment's trajectory kept).
        retimed: segments timed again, their spline closer to the checked path, because the replay
            of their first timing met a contact (:data:`~vkc_up.pipeline.execution.RETIME_SPLINE_TOLERANCES`).
        first_collision: the first colliding state ("" if none).
        sync_error: largest disagreement between planning and execution worlds after the action
            (robot joints, rad/m, and object positions, m).
        max_grasp_error: closed-chain motions: (m, rad) deviation of the object's base.
        backtracks: times the pick before this action was re-planned because this action failed.
        closed_chain_checked: the timed trajectory was verified to keep the articulated object's
            base at its pose (5 mm / 0.05 rad, :func:`vkc_up.timing.replay.grasp_error_hook`).
        note: what the record does not cover (e.g. a phase of a conventional action not replayed).
        cause: why its motion failed (a :class:`~vkc_up.motion.results.FailureCause` value, e.g.
            ``ik-unreachable``; "" otherwise).
        failure: the failed motion's details beyond its one-line reason (the IK's seeds, why each
            was rejected, the colliding pairs and their depths, ...); None otherwise.
    """

    index: int
    action: str
    status: str = "skipped"
    stage: str = ""
    reason: str = ""
    kind: str = ""
    attempts: int = 0
    evaluations: int = 0
    motion_time_s: float = 0.0
    base_cost: float = 0.0
    arm_cost: float = 0.0
    n_waypoints: int = 0
    duration_s: float = 0.0
    timing_time_s: float = 0.0
    verified: bool = False
    replay_states: int = 0
    replay_collisions: int = 0
    retimed: int = 0
    first_collision: str = ""
    sync_error: float = 0.0
    max_grasp_error: list[float] | None = None
    backtracks: int = 0
    closed_chain_checked: bool = False
    note: str = ""
    cause: str = ""
    failure: dict[str, Any] | None = None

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
        status: ``succeeded``, ``failed`` or ``timeout`` (the wall-clock cap ended the run).
        reason: the first failure ("" on success).
        outputs: output name -> path (``plan``, ``trajectory_json``, ``trajectory_csv``,
            ``summary``, ``animation``).
        times: wall times of the stages, s (``plan``, ``motion``, ``timing``, ``replay``, ``render``,
            ``total``).
        trajectory_duration_s: total duration of the timed trajectories, s.
        segments: the :class:`~vkc_up.timing.TimedSegment` of every successful action.
        end_state: the execution world's :class:`~vkc_up.motion.results.RobotState` when the run
            ended (robot, held objects, object poses and joint values): what the replayed
            trajectories did to the scene, not what the planner meant them to do.
        run_id: the id of the run whose outputs were written (:func:`~vkc_up.pipeline.run_folder.new_run_id`;
            "" without an output folder).
    """

    task: str
    options: PipelineOptions
    plan: Any
    actions: list[ActionRecord] = field(default_factory=list)
    success: bool = False
    status: str = "failed"
    reason: str = ""
    outputs: dict[str, str] = field(default_factory=dict)
    times: dict[str, float] = field(default_factory=dict)
    trajectory_duration_s: float = 0.0
    segments: list = field(default_factory=list, repr=False)
    end_state: RobotState | None = field(default=None, repr=False)
    run_id: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The content of ``summary.json``."""
        o = self.options
        return {
            "format": "vkc_up.summary/1",
            "run_id": self.run_id,
            "task": self.task, "encoding": o.encoding,
            "planner": self.plan.planner if self.plan is not None else o.planner,
            "motion": o.motion.backend, "timing": o.timing.method, "seed": o.seed,
            "success": self.success, "status": self.status, "reason": self.reason,
            "n_actions": len(self.actions),
            "n_succeeded": sum(a.ok for a in self.actions),
            "base_cost": float(sum(a.base_cost for a in self.actions)),
            "arm_cost": float(sum(a.arm_cost for a in self.actions)),
            "trajectory_duration_s": self.trajectory_duration_s,
            "times_s": dict(self.times),
            "actions": [a.to_dict() for a in self.actions],
            "outputs": dict(self.outputs),
        }
