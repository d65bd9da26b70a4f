"""What one instantiated action returns: its path, costs, time, success and the world state after it.

Costs are measured as the authors record them, so the figures compare: the **base cost** is the L1
length of the base's (x, y) path, ``sum_t |dx_t| + |dy_t|``; the **arm cost** is the L1 joint-space
length of the arm joints, ``sum_t sum_j |dq_j,t|``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from enum import Enum
from typing import Any, Mapping, Sequence, TypeVar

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


def _key(name: str, default=None):
    """A record field written to the JSON record under ``name`` (omitted while it is None)."""
    return field(default=default, metadata={"key": name})


def _record(facts) -> dict[str, Any]:
    """The fields of a record dataclass set (not None), under their JSON keys."""
    return {f.metadata["key"]: getattr(facts, f.name) for f in fields(facts)
            if getattr(facts, f.name) is not None}


F = TypeVar("F")


def _over(earlier: F, later: F) -> F:
    """``earlier`` with every field ``later`` sets (not None) taken from ``later``."""
    return replace(earlier, **{f.name: getattr(later, f.name) for f in fields(later)
                               if getattr(later, f.name) is not None})


@dataclass(frozen=True)
class ActionTimes:
    """Wall times of an action's searches, s (None: that search did not run)."""

    ik_s: float | None = _key("ik_time_s")  # the verified IK goals (seeding included)
    path_s: float | None = _key("rrt_time_s")  # the strategy's path to the goals (RRT-Connect or trajopt)
    continuation_s: float | None = _key("continuation_time_s")  # the closed-chain continuation
    lookahead_s: float | None = _key("lookahead_time_s")  # the pick's look-ahead
    trajopt_s: float | None = _key("trajopt_time_s")  # a closed-chain trajectory optimisation


@dataclass(frozen=True)
class SearchFacts:
    """What an action's searches found or used (None: not recorded for this action)."""

    grasp: int | None = _key("grasp")  # the grasp candidate taken (0-based)
    ik_goals: int | None = _key("ik_goals")  # verified IK goals the path could go to
    states_checked: int | None = _key("states_checked")  # the path planner's collision checks
    ik_calls: int | None = _key("ik_calls")  # the continuation's closed-chain IK solves
    planned_by: str | None = _key("planned_by")  # ``lookahead``: the pick's closed-chain plan was used
    lookahead_used: bool | None = _key("lookahead_used")  # the pick reached a look-ahead grasp


@dataclass(frozen=True)
class StraightLines:
    """The straight Cartesian lines of a staged pick / place (None: no such line)."""

    approach_waypoints: int | None = _key("approach_waypoints")
    approach_m: float | None = _key("approach_m")  # the approach's length actually travelled
    lower_waypoints: int | None = _key("lower_waypoints")


@dataclass(frozen=True)
class TrajOptFacts:
    """A closed-chain trajectory optimisation (None fields: not an optimised motion)."""

    iterations: int | None = _key("trajopt_iterations")
    cost: float | None = _key("trajopt_cost")
    # what initialised it: ``ik-goal`` (a straight path to a verified IK goal), ``rrt-connect``
    # (RRT-Connect's path, a free motion's last resort), ``lookahead`` or ``continuation`` (a
    # closed-chain motion's)
    init: str | None = _key("trajopt_init")

    @classmethod
    def of(cls, extra: Mapping[str, Any]) -> "TrajOptFacts":
        """The figures an optimised path carries in its ``extra`` (none for a sampled path)."""
        return cls(extra.get("trajopt_iterations"), extra.get("trajopt_cost"), extra.get("trajopt_init"))


@dataclass(frozen=True)
class PushFacts:
    """A planar push through a held tool (None fields: not a push)."""

    pushed_steps: int | None = _key("pushed_steps")  # steps pushed (all of them on success)
    steps: int | None = _key("steps")  # steps planned (on failure)
    distance_m: float | None = _key("push_distance_m")


@dataclass(frozen=True)
class Contact:
    """A colliding pair the IK met: its candidates in collision and its deepest signed distance."""

    pair: str
    candidates: int
    depth_m: float

    def to_dict(self) -> dict[str, Any]:
        return {"pair": self.pair, "candidates": self.candidates, "depth_m": self.depth_m}


@dataclass(frozen=True)
class IKReport:
    """What one IK solve did: seeds tried, rejected seeds per cause, the deepest colliding pairs,
    whether it stopped on its evaluation budget."""

    seeds: int
    rejected: Mapping[str, int]
    contacts: tuple[Contact, ...] = ()
    budget_exhausted: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {"seeds": self.seeds, "rejected": dict(self.rejected),
                "contacts": [c.to_dict() for c in self.contacts],
                "budget_exhausted": self.budget_exhausted}


@dataclass(frozen=True)
class SeedReport:
    """What the base seeder did (:class:`~vkc_up.motion.base_seeds.SeedStats` when the search
    ended): seeds handed out, candidates rejected by reason, and once the reach was checked the
    reach with the target's approach and the closest collision-free base distance (m)."""

    seeds: int
    rejected: Mapping[str, int]
    reach_m: float | None = None
    closest_free_m: float | None = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"seeds": self.seeds, "rejected": dict(self.rejected)}
        if self.reach_m is not None:
            out.update(reach_m=round(self.reach_m, 4),
                       closest_free_m=None if self.closest_free_m is None else round(self.closest_free_m, 4))
        return out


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
        tried: a failed multi-stage action's stage results, the failing one last (for the record).
        phases: the parts of an action that is one path but two motions (a conventional open's
            reach and operate), each as it was when planned (for the record).
        times: the searches' wall times (:class:`ActionTimes`).
        search: what the searches found (:class:`SearchFacts`).
        lines: a staged pick's or place's straight lines (:class:`StraightLines`).
        trajopt: a closed-chain trajectory optimisation's figures (:class:`TrajOptFacts`).
        push: a planar push's figures (:class:`PushFacts`).
        ik: the last IK solve's report (:class:`IKReport`; None if no IK ran).
        seeding: the base seeder's report (:class:`SeedReport`; None if it did not seed).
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
    ends_grasp: bool = False
    tried: tuple["ActionResult", ...] = ()
    phases: tuple["ActionResult", ...] = ()
    times: ActionTimes = ActionTimes()
    search: SearchFacts = SearchFacts()
    lines: StraightLines = StraightLines()
    trajopt: TrajOptFacts = TrajOptFacts()
    push: PushFacts = PushFacts()
    ik: IKReport | None = None
    seeding: SeedReport | None = None

    def record(self) -> dict[str, Any]:
        """Timings and counts for the record (summary.json's ``failure``, a stage's ``details``),
        under the keys summary.json has always used: ``ik_time_s``, ``rrt_time_s``, ...,
        ``ik``, ``base_seeds``, ``stages``, ``phases``."""
        out = {**_record(self.times), **_record(self.search), **_record(self.lines),
               **_record(self.trajopt), **_record(self.push)}
        if self.ik is not None:
            out["ik"] = self.ik.to_dict()
        if self.seeding is not None:
            out["base_seeds"] = self.seeding.to_dict()
        if self.stages or self.tried:
            out["stages"] = [p.to_dict() for p in self.stages or self.tried]
        if self.phases:
            out["phases"] = [p.to_dict() for p in self.phases]
        return out

    def to_dict(self, with_path: bool = False) -> dict[str, Any]:
        """JSON-friendly summary (paths only if ``with_path``)."""
        d: dict[str, Any] = {
            "action": self.action, "kind": self.kind, "success": self.success,
            "reason": self.reason, "base_cost": self.base_cost, "arm_cost": self.arm_cost,
            "time_s": self.time_s, "n_waypoints": 0 if self.path is None else int(len(self.path)),
            "max_grasp_error": None if self.max_grasp_error is None else list(self.max_grasp_error),
            "reached": self.reached,
            **({} if self.cause is None else {"cause": self.cause.value}),
            "details": self.record(),
        }
        if with_path and self.path is not None:
            d["joint_names"] = list(self.joint_names)
            d["path"] = self.path.tolist()
        if self.state_after is not None:
            d["state_after"] = self.state_after.to_dict()
        return d


def merged_facts(parts: Sequence[ActionResult]) -> dict[str, Any]:
    """The record fields of the stage results ``parts`` merged in order, a later stage's value over
    an earlier one's (field by field for times and counts): keyword arguments of an
    :class:`ActionResult` over all of them."""
    out: dict[str, Any] = {}
    for name in ("times", "search", "lines", "trajopt", "push"):
        merged = getattr(parts[0], name)
        for p in parts[1:]:
            merged = _over(merged, getattr(p, name))
        out[name] = merged
    for name in ("ik", "seeding"):
        out[name] = next((getattr(p, name) for p in reversed(parts) if getattr(p, name) is not None), None)
    return out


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
