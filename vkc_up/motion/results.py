"""What one instantiated action returns: its path, costs, time, success and the world state after it.

Costs are measured as the authors record them, so the figures compare: the **base cost** is the L1
length of the base's (x, y) path, ``sum_t |dx_t| + |dy_t|``; the **arm cost** is the L1 joint-space
length of the arm joints, ``sum_t sum_j |dq_j,t|``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Mapping, Sequence

import numpy as np


@dataclass
class RobotState:
    """The geometric state of a scene between actions.

    Attributes:
        base: (x, y, yaw) of the robot base.
        arm: arm joint values by robot joint name.
        object_joints: object -> {joint name (object's own URDF convention) -> value}.
        object_poses: rigid object -> (xyz, quat xyzw) of its root link in the world.
        held: stack of held object names (last = outermost, the chain's tip).
    """

    base: tuple[float, float, float]
    arm: dict[str, float]
    object_joints: dict[str, dict[str, float]] = field(default_factory=dict)
    object_poses: dict[str, tuple[tuple[float, ...], tuple[float, ...]]] = field(default_factory=dict)
    held: list[str] = field(default_factory=list)

    def copy(self) -> "RobotState":
        """A deep copy."""
        return RobotState(tuple(self.base), dict(self.arm),
                          {k: dict(v) for k, v in self.object_joints.items()},
                          {k: (tuple(p), tuple(q)) for k, (p, q) in self.object_poses.items()},
                          list(self.held))

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form."""
        return {"base": list(self.base), "arm": dict(self.arm),
                "object_joints": {k: dict(v) for k, v in self.object_joints.items()},
                "object_poses": {k: {"xyz": list(p), "quat": list(q)}
                                 for k, (p, q) in self.object_poses.items()},
                "held": list(self.held)}


def base_cost(xy: np.ndarray) -> float:
    """L1 length of a base path: ``sum_t |dx_t| + |dy_t|`` over an (N, 2) array."""
    xy = np.asarray(xy, float)
    return float(np.sum(np.abs(np.diff(xy, axis=0)))) if len(xy) > 1 else 0.0


def arm_cost(q: np.ndarray) -> float:
    """L1 joint-space length of an arm path over an (N, 6) array."""
    q = np.asarray(q, float)
    return float(np.sum(np.abs(np.diff(q, axis=0)))) if len(q) > 1 else 0.0


class ActionKind(str, Enum):
    """What an action's motion was (a ``str``, so records and JSON hold its value)."""

    GOTO = "goto"
    PICK = "pick"
    PLACE_RIGID = "place-rigid"
    PLACE_ARTICULATED = "place-articulated"
    PLACE_PUSHED = "place-pushed"
    MOVE_BASE = "move-base"
    ARM_PICK = "arm-pick"
    ARM_PLACE = "arm-place"
    ARM_PLACE_PUSHED = "arm-place-pushed"
    ARM_REACH = "arm-reach"
    ARM_OPERATE = "arm-operate"

    def __str__(self) -> str:
        return self.value


class FailureCause(str, Enum):
    """Why an action (or one of its stages) failed (a ``str``, so records and JSON hold its value)."""

    BAD_INPUT = "bad-input"  # the action cannot be posed in this state (not retried)
    IK_UNREACHABLE = "ik-unreachable"  # no verified IK goal for the target
    START_IN_COLLISION = "start-in-collision"
    GOAL_IN_COLLISION = "goal-in-collision"
    PATH_NOT_FOUND = "path-not-found"  # the path planner found no path within its budget
    CONSTRAINT_VIOLATED = "constraint-violated"  # a closed chain / planar push could not go on
    BUDGET_EXHAUSTED = "budget-exhausted"  # the action's evaluations were spent first
    TIMEOUT = "timeout"  # the run's wall-clock cap passed

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class ChainHold:
    """The held link of a closed-chain motion: the chain's tip link and the world pose it keeps
    (Eq. 3), which the timing's verification holds the timed trajectory to."""

    tip_link: str
    tip_pose: tuple[tuple[float, ...], tuple[float, ...]]

    @classmethod
    def at(cls, tip_link: str, pose) -> "ChainHold":
        return cls(tip_link, (tuple(map(float, pose[0])), tuple(map(float, pose[1]))))


@dataclass
class ActionResult:
    """The outcome of one action of a plan.

    Attributes:
        action: the PDDL action string, e.g. ``"(pick-vkc drawer0 handle vkc)"``.
        kind: ``goto``, ``pick``, ``place-rigid``, ``place-articulated``, or a baseline step
            (``move-base``, ``arm-pick``, ``arm-open`` ...).
        success: True if a collision-free path meeting the goal was found.
        reason: why it failed ("" on success): no IK, planner timeout, constraint violated, ...
        joint_names: the path's columns, in VKC joint names.
        path: (N, dof) joint path (None on failure).
        robot_path: robot joint -> values along the path (``base_x``, ``base_y``, ``base_yaw`` and
            the arm joints by their robot names).
        object_path: ``"<object>/<joint>"`` -> values along the path, in the object's own convention.
        base_cost: L1 length of the base (x, y) path (m).
        arm_cost: L1 joint-space length of the arm joints (rad).
        time_s: planning wall time (IK + search + post-processing).
        state_after: the scene state after the action (None on failure: the world is unchanged).
        max_grasp_error: for closed-chain motions, the largest (position m, angle rad) deviation of
            the object's base from its fixed pose over the returned waypoints.
        hold: for closed-chain motions, the :class:`ChainHold` (tip link and the pose it keeps).
        reached: for a closed-chain motion that stopped short, the object-joint value it reached
            (VKC convention; None otherwise).
        goal_index: which of the goals given to the path producer the path ends at.
        cause: why it failed (:class:`FailureCause`; None on success).
        evaluations: the evaluations the action spent (the count its budget bounds).
        chain_at_start: the objects the chain holds at the path's first row, when the action
            attached them itself before its path begins (a reach that is planned and checked but
            returned only as the start of the operate phase); None: the chain before the action.
        note: what the result does not say (for the record), e.g. a phase that is not timed.
        stage: the stage's name, for a result that is one stage of a multi-stage action.
        stages: a multi-stage action's stage results, in order, each with its own path and the
            state after it (the chain may change between them: a grasp attaches, a release
            detaches); the execution times and replays each in turn. Empty for one-stage actions.
        details: timings and counts for the record (IK time, planner time, states checked, ...);
            written to summary.json, never read by another module.
        ends_grasp: the hand's allowed contact with what it released ends with this stage (a
            place's retreat, :mod:`~vkc_up.motion.grasp_stages`): the execution world drops it too.
    """

    action: str
    kind: str
    success: bool
    reason: str = ""
    joint_names: list[str] = field(default_factory=list)
    path: np.ndarray | None = None
    robot_path: dict[str, np.ndarray] = field(default_factory=dict)
    object_path: dict[str, np.ndarray] = field(default_factory=dict)
    base_cost: float = 0.0
    arm_cost: float = 0.0
    time_s: float = 0.0
    state_after: RobotState | None = None
    max_grasp_error: tuple[float, float] | None = None
    hold: ChainHold | None = None
    reached: float | None = None
    goal_index: int = 0
    cause: FailureCause | None = None
    evaluations: int = 0
    chain_at_start: tuple[str, ...] | None = None
    note: str = ""
    stage: str = ""
    stages: tuple["ActionResult", ...] = ()
    details: dict[str, Any] = field(default_factory=dict)
    ends_grasp: bool = False

    def to_dict(self, with_path: bool = False) -> dict[str, Any]:
        """JSON-friendly summary (paths only if ``with_path``)."""
        d: dict[str, Any] = {
            "action": self.action, "kind": self.kind, "success": self.success,
            "reason": self.reason, "base_cost": self.base_cost, "arm_cost": self.arm_cost,
            "time_s": self.time_s, "n_waypoints": 0 if self.path is None else int(len(self.path)),
            "max_grasp_error": None if self.max_grasp_error is None else list(self.max_grasp_error),
            "reached": self.reached,
            **({} if self.cause is None else {"cause": self.cause.value}),
            "details": {k: v for k, v in self.details.items() if _jsonable(v)},
        }
        if with_path and self.path is not None:
            d["joint_names"] = list(self.joint_names)
            d["path"] = self.path.tolist()
        if self.state_after is not None:
            d["state_after"] = self.state_after.to_dict()
        return d


def _jsonable(v: Any) -> bool:
    return isinstance(v, (int, float, str, bool, type(None), list, tuple, dict))


def split_path(path: np.ndarray, joint_names: Sequence[str], robot_names: Mapping[str, str],
               object_names: Mapping[str, tuple[str, float, float]]) -> tuple[dict, dict]:
    """Map a VKC path back to robot and object joints.

    Args:
        path: (N, dof) path in VKC joint order.
        joint_names: VKC joint names (the path's columns).
        robot_names: VKC joint -> robot joint name (``base_x``/``base_y``/``base_yaw``/arm names).
        object_names: VKC joint -> (``"<object>/<joint>"``, sign, offset): source = sign * q + offset.

    Returns:
        (robot_path, object_path) dictionaries of 1-D arrays.
    """
    robot, obj = {}, {}
    for i, n in enumerate(joint_names):
        if n in robot_names:
            robot[robot_names[n]] = path[:, i].copy()
        elif n in object_names:
            key, sign, off = object_names[n]
            obj[key] = sign * path[:, i] + off
    return robot, obj
