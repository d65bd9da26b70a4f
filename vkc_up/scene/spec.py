"""The task specification both planning encodings and the motion side are generated from.

A :class:`TaskSpec` holds symbolic *and* geometric information, so one spec feeds the VKC and the
conventional PDDL encodings (:mod:`vkc_up.domains`) and, later, the per-action motion problems:

- **objects** (:class:`ObjectSpec`): ``rigid``, ``tool`` or ``articulated``; graspability; a model (URDF
  path or generator name); a grasp (:class:`Grasp`: attach link + transform from the attach link's frame to
  the end-effector frame); for articulated objects the joint name, the fixed base pose, the named joint
  values (:class:`JointState`, e.g. ``opened`` / ``closed``) and the places they contain;
- **places** (:class:`Place`): named poses a rigid object or tool can be put at (xyz + quaternion xyzw
  in the world, optional free axes), whether only a tool can reach them (under a table), whether a tool
  can push an object there (on the floor), which objects they accept, and the pre-sampled robot base
  pose from which the conventional encoding reaches them;
- **robot** (:class:`RobotSpec`): model (and its generator ``params``, e.g. the base collision
  variant), start base pose ``(x, y, yaw)``, start arm joint values by joint name, optional named
  whole-body configurations (targets of ``goto-vkc``);
- **obstacles** (:class:`Obstacle`): static boxes or models (tables, walls) with their pose;
- **initial** / **goal**: object name -> state name (a place name for rigid objects and tools, a
  joint-state name such as ``opened`` for articulated objects); ``blocked`` places are occupied by
  something that is not a task object.

Symbols: a place's PDDL name is its name; an articulated object's joint state ``opened`` becomes the
PDDL state ``<object>_opened`` (:meth:`TaskSpec.state_symbol`). Units are SI, angles radians,
quaternions ``(x, y, z, w)`` as PyBullet uses them. Joint values are in the object's own URDF convention
(not the inverted-chain convention of the authors' code: their cabinet objective +1.5 is -1.5 here).

Validation happens on construction (:meth:`TaskSpec.validate`, called by :meth:`TaskSpec.from_dict`
and :func:`load_task`) and raises :class:`~vkc_up.errors.TaskSpecError` naming the offending entry,
e.g. ``objects[2] (ball_3): unknown kind 'soft'``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

from vkc_up.errors import TaskSpecError, brief
from vkc_up.input_files import MAX_TASK_BYTES, read_text

KINDS = ("rigid", "tool", "articulated")
FREE_AXES = ("x", "y", "z", "roll", "pitch", "yaw")
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")
#: names the encodings use for their own objects; a task may not reuse them.
RESERVED_NAMES = frozenset({"vkc", "start", "base_start", "object", "either"})
#: the most objects a task may have (the grounded problem and the motion world grow with them).
MAX_OBJECTS = 256
#: the most places a task may have (the grounded actions grow with objects times places).
MAX_PLACES = 4 * MAX_OBJECTS
#: the most obstacles a task may have (each is a body in every motion world and collision check).
MAX_OBSTACLES = MAX_PLACES
#: the longest name a spec may give an object, place, state, obstacle or configuration.
MAX_NAME = 100
#: text YAML 1.1 leaves a string although it reads as a number (``1e-3``: no dot).
_NUMBER_TEXT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def _fail(where: str, what: str) -> TaskSpecError:
    return TaskSpecError(f"{where}: {what}" if where else what)


def _shown(name: Any) -> str:
    """A name as an error message shows it: plain if it is a short string, else briefly quoted."""
    return name if isinstance(name, str) and len(name) <= 40 and name.isprintable() else brief(name, 40)


def _some(names, limit: int = 8) -> str:
    """At most ``limit`` names, comma-separated, each shown briefly (a long list stays one short line)."""
    names = list(names)
    shown = ", ".join(_shown(n) for n in names[:limit])
    return shown + (f", ... ({len(names)} in all)" if len(names) > limit else "")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = " (YAML 1.1 reads a number without a dot, such as 1e-3, as text: write 1.0e-3)" \
            if isinstance(value, str) and _NUMBER_TEXT.match(value) else ""
        raise _fail(where, f"expected a number, got {brief(value)}{hint}")
    try:
        number = float(value)
    except OverflowError:
        raise _fail(where, f"number {brief(value)} is out of range") from None
    if not math.isfinite(number):
        raise _fail(where, f"expected a finite number, got {brief(value)}")
    return number


def _vector(value: Any, n: int, where: str) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise _fail(where, f"expected a list of {n} numbers, got {brief(value)}")
    return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))


def _check_name(name: Any, where: str) -> str:
    if not isinstance(name, str) or not _NAME.match(name) or len(name) > MAX_NAME:
        raise _fail(where, f"invalid name {brief(name)} (letters, digits, '_' or '-', starting with a letter, "
                           f"at most {MAX_NAME} characters)")
    if name.lower() in RESERVED_NAMES:
        raise _fail(where, f"name {name!r} is reserved by the encodings")
    return name


def _mapping(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _fail(where, f"expected a mapping, got {type(value).__name__}")
    return value


def _no_unknown_keys(d: Mapping[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted((k for k in d if k not in allowed), key=str)
    if unknown:
        raise _fail(where, f"unknown key(s) {_some([brief(k, 40) for k in unknown], 4)}; expected some of "
                           f"{', '.join(sorted(allowed))}")


def is_model_file(model: Any) -> bool:
    """``model`` names a URDF file (not a model generator, not absent)."""
    if not isinstance(model, str) or not model:
        return False
    from vkc_up.kinematics.models import OBJECT_GENERATORS

    return model not in OBJECT_GENERATORS


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a rotation by ``yaw`` radians about the world z axis."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


@dataclass(frozen=True)
class Pose:
    """A rigid transform: translation ``xyz`` (m) and unit quaternion ``quat`` (x, y, z, w)."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    @classmethod
    def from_value(cls, value: Any, where: str) -> "Pose":
        """Parse ``{xyz: [..], quat: [x, y, z, w]}`` or ``{xyz: [..], yaw: a}`` (quat defaults to identity)."""
        d = _mapping(value, where)
        _no_unknown_keys(d, {"xyz", "quat", "yaw"}, where)
        if "xyz" not in d:
            raise _fail(where, "missing 'xyz'")
        xyz = _vector(d["xyz"], 3, f"{where}.xyz")
        if "quat" in d and "yaw" in d:
            raise _fail(where, "give either 'quat' or 'yaw', not both")
        if "yaw" in d:
            quat = yaw_quat(_number(d["yaw"], f"{where}.yaw"))
        else:
            quat = _vector(d.get("quat", (0.0, 0.0, 0.0, 1.0)), 4, f"{where}.quat")
        norm = math.sqrt(sum(q * q for q in quat))
        if norm < 1e-9:
            raise _fail(f"{where}.quat", f"zero quaternion {list(quat)}")
        if abs(norm - 1.0) > 1e-3:
            raise _fail(f"{where}.quat", f"quaternion {list(quat)} is not unit length (norm {norm:.4f})")
        if abs(norm - 1.0) > 1e-12:
            quat = tuple(q / norm for q in quat)
        return cls(xyz, quat)  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        return {"xyz": list(self.xyz), "quat": list(self.quat)}


@dataclass(frozen=True)
class BasePose:
    """A planar robot base pose: ``x``, ``y`` (m) and ``yaw`` (rad) of the base in the world."""

    x: float
    y: float
    yaw: float = 0.0

    @classmethod
    def from_value(cls, value: Any, where: str) -> "BasePose":
        """Parse ``[x, y, yaw]``."""
        x, y, yaw = _vector(value, 3, where)
        return cls(x, y, yaw)

    def to_list(self) -> list[float]:
        return [self.x, self.y, self.yaw]


@dataclass(frozen=True)
class Grasp:
    """How the end effector holds an object: the attach link and the transform from the attach link's
    frame to the end-effector frame (``^{at}T_{ee}``; its inverse is the VKC's virtual attachment joint).
    ``pin``: this grasp is the only one a pick tries (no grasp candidates,
    :mod:`vkc_up.motion.grasp_candidates`)."""

    link: str
    pose: Pose = field(default_factory=Pose)
    pin: bool = False

    @classmethod
    def from_value(cls, value: Any, where: str) -> "Grasp":
        d = _mapping(value, where)
        _no_unknown_keys(d, {"link", "xyz", "quat", "yaw", "pin"}, where)
        link = d.get("link")
        if not isinstance(link, str) or not link:
            raise _fail(where, f"missing or invalid 'link' {brief(link)}")
        pin = d.get("pin", False)
        if not isinstance(pin, bool):
            raise _fail(f"{where}.pin", f"expected true or false, got {brief(pin)}")
        pose = Pose.from_value({k: v for k, v in d.items() if k not in ("link", "pin")}
                               | {"xyz": d.get("xyz", [0, 0, 0])}, where)
        return cls(link, pose, pin)

    def to_dict(self) -> dict[str, Any]:
        return {"link": self.link, **self.pose.to_dict(), **({"pin": True} if self.pin else {})}


@dataclass(frozen=True)
class JointState:
    """A named joint value of an articulated object (e.g. ``opened`` = -1.5 rad).

    Attributes:
        name: local name (``opened``); the PDDL state is ``<object>_<name>``.
        value: joint value in the object's URDF convention (rad or m).
        opens: True if at this value the places the object contains are reachable.
        base: pre-sampled robot base pose from which the handle is reached at this value
            (conventional encoding).
    """

    name: str
    value: float
    opens: bool = False
    base: BasePose | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name, "value": self.value, "opens": self.opens}
        if self.base is not None:
            d["base"] = self.base.to_list()
        return d


@dataclass(frozen=True)
class Place:
    """A named pose rigid objects and tools can be put at.

    Attributes:
        name: PDDL state name.
        pose: world pose of the root link of an object put here.
        free_axes: axes along/about which the pose may vary (e.g. ``("yaw",)`` on a table top).
        tool_only: the bare hand cannot reach it, a held tool can (``ToolReachable``).
        on_floor: a tool can push an object to or from here (objects held through a tool may only be
            placed at or picked from such places).
        accepts: object names that may be put here; empty means every rigid object and tool.
        base: pre-sampled robot base pose from which it is reached (conventional encoding).
        support: the obstacle it lies on, if any (informational, for the motion side).
    """

    name: str
    pose: Pose
    free_axes: tuple[str, ...] = ()
    tool_only: bool = False
    on_floor: bool = False
    accepts: tuple[str, ...] = ()
    base: BasePose | None = None
    support: str | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name, "pose": self.pose.to_dict()}
        if self.free_axes:
            d["free_axes"] = list(self.free_axes)
        if self.tool_only:
            d["tool_only"] = True
        if self.on_floor:
            d["on_floor"] = True
        if self.accepts:
            d["accepts"] = list(self.accepts)
        if self.base is not None:
            d["base"] = self.base.to_list()
        if self.support is not None:
            d["support"] = self.support
        return d


@dataclass(frozen=True)
class ObjectSpec:
    """A task object.

    Attributes:
        name: PDDL object name.
        kind: ``rigid``, ``tool`` (a rigid object that extends the chain to reach ``tool_only`` places)
            or ``articulated``.
        graspable: whether the robot can grasp it (``Graspable(o, v)``).
        model: URDF path or model-generator name (optional for purely symbolic tasks).
        params: model-generator parameters (sizes, ...).
        grasp: attach link and grasp transform.
        joint: articulated objects: the joint the states set.
        pose: articulated objects: the fixed world pose of the object's base link.
        states: articulated objects: the named joint values.
        contains: articulated objects: places inside it (``ContainSpace(o, s)``).
    """

    name: str
    kind: str
    graspable: bool = True
    model: str | None = None
    params: Mapping[str, Any] = field(default_factory=dict)
    grasp: Grasp | None = None
    joint: str | None = None
    pose: Pose | None = None
    states: tuple[JointState, ...] = ()
    contains: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        # A URDF file's links and joints are namespaced in the scene (``<name>_<link>``, as the
        # generated models name theirs), so two objects from one file do not clash; the grasp link
        # and the joint, written as the file names them, are held as the scene names them.
        if not (is_model_file(self.model) and isinstance(self.name, str)):
            return
        from vkc_up.kinematics.models.urdf_objects import namespaced

        if self.grasp is not None and isinstance(self.grasp.link, str):
            object.__setattr__(self, "grasp", replace(self.grasp, link=namespaced(self.grasp.link, self.name)))
        if isinstance(self.joint, str):
            object.__setattr__(self, "joint", namespaced(self.joint, self.name))

    def state(self, local: str) -> JointState:
        for st in self.states:
            if st.name == local:
                return st
        raise TaskSpecError(f"object {self.name}: no joint state {brief(local)}; it has "
                            f"{_some(s.name for s in self.states) or 'none'}")

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name, "kind": self.kind}
        if not self.graspable:
            d["graspable"] = False
        if self.model is not None:
            d["model"] = self.model
        if self.params:
            d["params"] = dict(self.params)
        if self.grasp is not None:
            d["grasp"] = self.grasp.to_dict()
        if self.joint is not None:
            d["joint"] = self.joint
        if self.pose is not None:
            d["pose"] = self.pose.to_dict()
        if self.states:
            d["states"] = [s.to_dict() for s in self.states]
        if self.contains:
            d["contains"] = list(self.contains)
        return d


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle: an axis-aligned (in its own frame) box of full extents ``box`` centred at
    ``pose``, or a ``model`` (URDF path or generator name) whose root link sits at ``pose``."""

    name: str
    pose: Pose
    box: tuple[float, float, float] | None = None
    model: str | None = None
    params: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name, "pose": self.pose.to_dict()}
        if self.box is not None:
            d["box"] = list(self.box)
        if self.model is not None:
            d["model"] = self.model
        if self.params:
            d["params"] = dict(self.params)
        return d


@dataclass(frozen=True)
class RobotConfig:
    """A named whole-body robot configuration (a ``config`` of ``vkcState``; target of ``goto-vkc``)."""

    base: BasePose
    arm: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class RobotSpec:
    """The robot: model, start base pose, start arm joint values (by joint name), named configurations.

    ``model`` is a shipped robot name (``husky_ur5e``, ``panda``, ...) or the path of a robot file
    (:mod:`vkc_up.robots.description`); joints ``arm`` leaves out start at the robot's home.
    ``params`` may only select a shipped variant (``{"collision": "box"}`` on ``husky_ur5e``: the
    Husky's box footprint, ``husky_ur5e_box``).
    """

    model: str = "husky_ur5e"
    base: BasePose = field(default_factory=lambda: BasePose(0.0, 0.0, 0.0))
    arm: Mapping[str, float] = field(default_factory=dict)
    configs: Mapping[str, RobotConfig] = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"model": self.model, "base": self.base.to_list()}
        if self.params:
            d["params"] = dict(self.params)
        if self.arm:
            d["arm"] = dict(self.arm)
        if self.configs:
            d["configs"] = {k: {"base": c.base.to_list(), **({"arm": dict(c.arm)} if c.arm else {})}
                            for k, c in self.configs.items()}
        return d


class _NameClaims:
    """PDDL symbols claimed so far: places, objects and joint states share one case-insensitive
    namespace."""

    def __init__(self, task_label: str) -> None:
        self.task_label = task_label
        self.seen: dict[str, str] = {}

    def __call__(self, symbol: str, what: str) -> None:
        key = symbol.lower()
        if key in self.seen:
            raise TaskSpecError(f"{self.task_label}: name {symbol!r} used twice ({self.seen[key]} and {what}); "
                                f"PDDL names must be unique (case-insensitive)")
        self.seen[key] = what


@dataclass
class TaskSpec:
    """A mobile-manipulation task: scene, robot, initial state and goal. See the module docstring."""

    name: str
    objects: tuple[ObjectSpec, ...]
    places: tuple[Place, ...]
    initial: Mapping[str, str]
    goal: Mapping[str, str]
    robot: RobotSpec = field(default_factory=RobotSpec)
    obstacles: tuple[Obstacle, ...] = ()
    blocked: tuple[str, ...] = ()
    goal_robot: str | None = None
    description: str = ""
    #: grasp-stage distances (m) over the defaults of :class:`vkc_up.motion.kinds.grasp_stages.GraspStageOptions`
    grasp_stages: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.objects = tuple(self.objects)
        self.places = tuple(self.places)
        self.obstacles = tuple(self.obstacles)
        self.blocked = tuple(self.blocked)
        self.initial = dict(self.initial)
        self.goal = dict(self.goal)
        self.validate()

    # ----------------------------------------------------------------------------------------- lookup
    def object(self, name: str) -> ObjectSpec:
        for o in self.objects:
            if o.name == name:
                return o
        raise TaskSpecError(f"task {brief(self.name)}: unknown object {brief(name)}")

    def place(self, name: str) -> Place:
        for p in self.places:
            if p.name == name:
                return p
        raise TaskSpecError(f"task {brief(self.name)}: unknown place {brief(name)}")

    def state_symbol(self, obj: str, state: str) -> str:
        """PDDL state name of ``obj`` being in ``state`` (a place name, or a local joint-state name)."""
        if self.object(obj).kind == "articulated":
            return f"{obj}_{state}"
        return state

    def state_symbols(self) -> list[str]:
        """Every PDDL state: places first, then the joint states of articulated objects."""
        out = [p.name for p in self.places]
        for o in self.objects:
            out.extend(f"{o.name}_{s.name}" for s in o.states)
        return out

    def pose_of(self, obj: str, state: str | None = None) -> Pose | None:
        """World pose of ``obj``'s root link in ``state`` (default: its initial state).

        Rigid objects and tools: the pose of the place. Articulated objects: their fixed base ``pose``
        (None for a purely symbolic spec), whatever the joint state.
        """
        o = self.object(obj)
        if o.kind == "articulated":
            return o.pose
        return self.place(self.initial[obj] if state is None else state).pose

    def joint_value_of(self, obj: str, state: str | None = None) -> float | None:
        """Joint value of articulated ``obj`` in joint state ``state`` (default: its initial state);
        None for rigid objects and tools."""
        o = self.object(obj)
        if o.kind != "articulated":
            return None
        return o.state(self.initial[obj] if state is None else state).value

    def container_of(self, place: str) -> ObjectSpec | None:
        for o in self.objects:
            if place in o.contains:
                return o
        return None

    def accepts(self, place: Place, obj: ObjectSpec) -> bool:
        """Whether ``obj`` may be put at ``place`` (rigid objects and tools only; ``accepts`` list)."""
        if obj.kind == "articulated":
            return False
        return not place.accepts or obj.name in place.accepts

    # ------------------------------------------------------------------------------------- validation
    def validate(self) -> None:
        """Check names, references and the consistency of initial state and goal.

        Raises:
            TaskSpecError: naming the offending entry.
        """
        if not isinstance(self.name, str) or not self.name:
            raise TaskSpecError(f"task: 'name' must be a non-empty string, got {brief(self.name)}")
        if not isinstance(self.description, str):
            raise TaskSpecError(f"task {brief(self.name)}: 'description' must be a string, "
                                f"got {type(self.description).__name__}")
        if not self.objects:
            raise TaskSpecError(f"{self._label()}: no objects")
        if len(self.objects) > MAX_OBJECTS:
            raise TaskSpecError(f"{self._label()}: {len(self.objects)} objects; at most {MAX_OBJECTS} are "
                                f"supported")
        if len(self.places) > MAX_PLACES:
            raise TaskSpecError(f"{self._label()}: {len(self.places)} places; at most {MAX_PLACES} are "
                                f"supported")
        if len(self.obstacles) > MAX_OBSTACLES:
            raise TaskSpecError(f"{self._label()}: {len(self.obstacles)} obstacles; at most {MAX_OBSTACLES} "
                                f"are supported")
        claim = _NameClaims(self._label())
        self._validate_places(claim)
        for i, o in enumerate(self.objects):
            self._validate_object(i, o, claim)
        self._validate_obstacles()
        self._validate_containers()
        t = self._label()
        for b in self.blocked:
            if b not in {p.name for p in self.places}:
                raise TaskSpecError(f"{t}: blocked: unknown place {brief(b)}")
        for name in self.robot.configs:
            _check_name(name, f"{t}: robot.configs")
        if self.goal_robot is not None and self.goal_robot not in self.robot.configs:
            raise TaskSpecError(f"{t}: goal robot configuration {brief(self.goal_robot)} is not in "
                                f"robot.configs")
        self._check_assignment("initial", self.initial, complete=True)
        self._check_assignment("goal", self.goal, complete=False)
        if not self.goal and self.goal_robot is None:
            raise TaskSpecError(f"{t}: empty goal")

    def _label(self) -> str:
        return f"task {brief(self.name)}"

    def _validate_places(self, claim: "_NameClaims") -> None:
        t = self._label()
        for i, p in enumerate(self.places):
            _check_name(p.name, f"{t}: places[{i}]")
            claim(p.name, f"place {p.name}")
            for ax in p.free_axes:
                if ax not in FREE_AXES:
                    raise TaskSpecError(f"{t}: place {p.name}: unknown free axis {brief(ax)}; expected some "
                                        f"of {', '.join(FREE_AXES)}")

    def _validate_object(self, i: int, o: ObjectSpec, claim: "_NameClaims") -> None:
        t = self._label()
        where = f"{t}: objects[{i}] ({_shown(o.name)})"
        _check_name(o.name, f"{t}: objects[{i}]")
        claim(o.name, f"object {o.name}")
        if o.kind not in KINDS:
            raise TaskSpecError(f"{where}: unknown kind {brief(o.kind)}; expected one of {', '.join(KINDS)}")
        if o.kind != "articulated":
            if o.joint is not None or o.states or o.contains:
                raise TaskSpecError(f"{where}: only articulated objects have 'joint', 'states' or "
                                    f"'contains' (kind is {o.kind})")
            if o.pose is not None:
                raise TaskSpecError(f"{where}: a {o.kind} object takes its pose from its place; "
                                    f"remove 'pose'")
            return
        if not o.joint:
            raise TaskSpecError(f"{where}: an articulated object needs 'joint'")
        if len(o.states) < 2:
            raise TaskSpecError(f"{where}: an articulated object needs at least two joint states")
        local: set[str] = set()
        for s in o.states:
            _check_name(s.name, f"{where}: states")
            if s.name in local:
                raise TaskSpecError(f"{where}: joint state {s.name!r} used twice")
            local.add(s.name)
            claim(f"{o.name}_{s.name}", f"joint state {s.name} of {o.name}")
        place_names = {p.name for p in self.places}
        for c in o.contains:
            if c not in place_names:
                raise TaskSpecError(f"{where}: contains unknown place {brief(c)}")
        if o.contains and not any(s.opens for s in o.states):
            raise TaskSpecError(f"{where}: contains {_some(o.contains)} but no joint state "
                                f"has 'opens: true', so they could never be reached")

    def _validate_containers(self) -> None:
        """Each place is in at most one container; ``accepts`` and ``support`` name what exists."""
        t = self._label()
        containers: dict[str, str] = {}
        for o in self.objects:
            for c in o.contains:
                if c in containers:
                    raise TaskSpecError(f"{t}: place {c!r} is contained in both {containers[c]} and {o.name}")
                containers[c] = o.name
        names = {o.name for o in self.objects}
        supports = names | {b.name for b in self.obstacles}
        for p in self.places:
            for a in p.accepts:
                if a not in names:
                    raise TaskSpecError(f"{t}: place {p.name}: 'accepts' names unknown object {brief(a)}")
            if p.tool_only and not p.on_floor:
                raise TaskSpecError(f"{t}: place {p.name}: a tool-only place must be 'on_floor' "
                                    f"(a tool pushes objects to and from it)")
            if p.support is not None and p.support not in supports:
                raise TaskSpecError(f"{t}: place {p.name}: 'support' {brief(p.support)} is neither an "
                                    f"obstacle nor an object")

    def _validate_obstacles(self) -> None:
        """Obstacle names are unique and differ from every object's (the motion world keys bodies by
        name); a place may share its obstacle's name (``table_1`` on table ``table_1``)."""
        t = self._label()
        objects = {o.name.lower() for o in self.objects}
        obstacle_names: set[str] = set()
        for i, o in enumerate(self.obstacles):
            _check_name(o.name, f"{t}: obstacles[{i}]")
            if o.name in obstacle_names:
                raise TaskSpecError(f"{t}: obstacle name {o.name!r} used twice")
            if o.name.lower() in objects:
                raise TaskSpecError(f"{t}: obstacle {o.name!r} has the name of an object")
            obstacle_names.add(o.name)
            if o.box is None and o.model is None:
                raise TaskSpecError(f"{t}: obstacle {o.name}: give 'box' or 'model'")
            if o.box is not None and any(v <= 0 for v in o.box):
                raise TaskSpecError(f"{t}: obstacle {o.name}: box extents must be > 0, got {list(o.box)}")

    def _check_assignment(self, label: str, assignment: Mapping[str, str], complete: bool) -> None:
        t = f"{self._label()}: {label}"
        names = {o.name for o in self.objects}
        used: dict[str, str] = {}
        for obj, state in assignment.items():
            if obj not in names:
                raise TaskSpecError(f"{t}: unknown object {brief(obj)}; objects are {_some(sorted(names))}")
            o = self.object(obj)
            if not isinstance(state, str):
                raise TaskSpecError(f"{t}: state of {obj} must be a name, got {brief(state)}")
            if o.kind == "articulated":
                self._check_joint_state(t, o, state)
                continue
            try:
                place = self.place(state)
            except TaskSpecError:
                raise TaskSpecError(f"{t}: {obj} is put at unknown place {brief(state)}") from None
            if not self.accepts(place, o):
                raise TaskSpecError(f"{t}: place {state} does not accept {obj} "
                                    f"(accepts {_some(place.accepts)})")
            if state in used:
                raise TaskSpecError(f"{t}: state {state!r} used twice ({used[state]} and {obj}); "
                                    f"a place holds one object")
            if state in self.blocked:
                raise TaskSpecError(f"{t}: {obj} is put at blocked place {state!r}")
            used[state] = obj
        if complete:
            missing = sorted(names - set(assignment))
            if missing:
                raise TaskSpecError(f"{t}: no state for object(s) {_some(missing)}")

    def _check_joint_state(self, t: str, o: ObjectSpec, state: str) -> None:
        if state in {s.name for s in o.states}:
            return
        have = _some(s.name for s in o.states)
        if state in {p.name for p in self.places}:
            raise TaskSpecError(f"{t}: articulated object {o.name} given the pose {state!r}; it takes a "
                                f"joint state ({have})")
        raise TaskSpecError(f"{t}: {o.name} has no joint state {brief(state)}; it has {have}")

    # ---------------------------------------------------------------------------------- (de)serialise
    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name}
        if self.description:
            d["description"] = self.description
        d["robot"] = self.robot.to_dict()
        d["objects"] = [o.to_dict() for o in self.objects]
        d["places"] = [p.to_dict() for p in self.places]
        if self.obstacles:
            d["obstacles"] = [o.to_dict() for o in self.obstacles]
        if self.blocked:
            d["blocked"] = list(self.blocked)
        d["initial"] = dict(self.initial)
        d["goal"] = dict(self.goal)
        if self.goal_robot is not None:
            d["goal_robot"] = self.goal_robot
        if self.grasp_stages:
            d["grasp_stages"] = dict(self.grasp_stages)
        return d

    @classmethod
    def from_dict(cls, data: Any, source: str = "") -> "TaskSpec":
        """Build and validate a spec from plain data (as loaded from YAML).

        Args:
            data: the mapping (see :meth:`to_dict` for the layout).
            source: a file name to prefix error messages with.

        Raises:
            TaskSpecError: naming the offending entry.
        """
        pre = f"{source}: " if source else ""
        try:
            return _from_dict(data)
        except TaskSpecError as err:
            raise TaskSpecError(f"{pre}{err}") from None
        except RecursionError:
            raise TaskSpecError(f"{pre}task: the data is nested too deeply") from None


#: the most entries any list of a task file may have, checked before its entries are built (the
#: per-kind caps, :data:`MAX_PLACES` and the like, are checked after): bounds the time spent on a file
#: listing thousands of entries
MAX_LIST_ENTRIES = 2 * MAX_PLACES


def _list(d: Mapping[str, Any], key: str, where: str) -> list[Any]:
    value = d.get(key, [])
    if value is None:
        return []
    if not isinstance(value, list):
        raise _fail(f"{where}.{key}" if where else key, f"expected a list, got {type(value).__name__}")
    if len(value) > MAX_LIST_ENTRIES:
        raise _fail(f"{where}.{key}" if where else key,
                    f"{len(value)} entries, more than the cap of {MAX_LIST_ENTRIES}")
    return value


def _names(d: Mapping[str, Any], key: str, where: str) -> tuple[str, ...]:
    """A list of names (``contains``, ``accepts``, ``free_axes``, ``blocked``)."""
    values = _list(d, key, where)
    for i, v in enumerate(values):
        if not isinstance(v, str):
            raise _fail(f"{where}.{key}[{i}]" if where else f"{key}[{i}]", f"expected a name, got {brief(v)}")
    return tuple(values)


def _bool(d: Mapping[str, Any], key: str, default: bool, where: str) -> bool:
    value = d.get(key, default)
    if not isinstance(value, bool):
        raise _fail(f"{where}.{key}", f"expected true or false, got {brief(value)}")
    return value


def _opt_str(d: Mapping[str, Any], key: str, where: str) -> str | None:
    value = d.get(key)
    if value is not None and not isinstance(value, str):
        raise _fail(f"{where}.{key}", f"expected a string, got {brief(value)}")
    return value


def _key(k: Any) -> str:
    """A mapping key as a name: YAML reads ``1:`` or ``yes:`` as a number or boolean."""
    return k if isinstance(k, str) else brief(k, 40)


def _joint_values(value: Any, where: str) -> dict[str, float]:
    d = _mapping(value, where)
    return {_key(k): _number(v, f"{where}.{_key(k)}") for k, v in d.items()}


def _opt(d: Mapping[str, Any], key: str, parse, where: str):
    """``parse(d[key], where.key)``, or None if the key is missing or null."""
    return parse(d[key], f"{where}.{key}") if d.get(key) is not None else None


def _params(d: Mapping[str, Any], where: str) -> dict[str, Any]:
    return {_key(k): v for k, v in _mapping(d.get("params", {}) or {}, f"{where}.params").items()}


def _robot_from(d: Mapping[str, Any]) -> RobotSpec:
    rd = _mapping(d.get("robot", {}) or {}, "robot")
    _no_unknown_keys(rd, {"model", "base", "arm", "configs", "params"}, "robot")
    configs = {}
    for cname, cval in _mapping(rd.get("configs", {}) or {}, "robot.configs").items():
        w = f"robot.configs.{_key(cname)}"
        cd = _mapping(cval, w)
        _no_unknown_keys(cd, {"base", "arm"}, w)
        configs[_key(cname)] = RobotConfig(BasePose.from_value(cd.get("base"), f"{w}.base"),
                                           _joint_values(cd.get("arm", {}) or {}, f"{w}.arm"))
    return RobotSpec(model=_opt_str(rd, "model", "robot") or "husky_ur5e",
                     base=BasePose.from_value(rd.get("base", [0.0, 0.0, 0.0]), "robot.base"),
                     arm=_joint_values(rd.get("arm", {}) or {}, "robot.arm"),
                     configs=configs,
                     params=_params(rd, "robot"))


def _place_from(i: int, pv: Any) -> Place:
    w = f"places[{i}]"
    pd = _mapping(pv, w)
    if "joint" in pd or "value" in pd:
        raise _fail(w, "a place is a pose; joint values belong to an articulated object's 'states'")
    _no_unknown_keys(pd, {"name", "pose", "free_axes", "tool_only", "on_floor", "accepts", "base",
                          "support"}, w)
    if "pose" not in pd:
        raise _fail(f"{w} ({_shown(pd.get('name'))})", "missing 'pose'")
    return Place(
        name=pd.get("name"),
        pose=Pose.from_value(pd["pose"], f"{w}.pose"),
        free_axes=_names(pd, "free_axes", w),
        tool_only=_bool(pd, "tool_only", False, w),
        on_floor=_bool(pd, "on_floor", False, w),
        accepts=_names(pd, "accepts", w),
        base=_opt(pd, "base", BasePose.from_value, w),
        support=_opt_str(pd, "support", w),
    )


def _state_from(sw: str, sv: Any) -> JointState:
    sd = _mapping(sv, sw)
    if "pose" in sd or "xyz" in sd:
        raise _fail(sw, "an articulated object's states are joint values ('value'), not poses")
    _no_unknown_keys(sd, {"name", "value", "opens", "base"}, sw)
    if "value" not in sd:
        raise _fail(sw, "missing joint 'value'")
    return JointState(
        name=sd.get("name"),
        value=_number(sd["value"], f"{sw}.value"),
        opens=_bool(sd, "opens", False, sw),
        base=_opt(sd, "base", BasePose.from_value, sw),
    )


def _object_from(i: int, ov: Any) -> ObjectSpec:
    od = _mapping(ov, f"objects[{i}]")
    w = f"objects[{i}] ({_shown(od.get('name'))})"
    _no_unknown_keys(od, {"name", "kind", "graspable", "model", "params", "grasp", "joint", "pose",
                          "states", "contains"}, w)
    states = [_state_from(f"{w}.states[{j}]", sv) for j, sv in enumerate(_list(od, "states", w))]
    return ObjectSpec(
        name=od.get("name"),
        kind=od.get("kind", "rigid"),
        graspable=_bool(od, "graspable", True, w),
        model=_opt_str(od, "model", w),
        params=_params(od, w),
        grasp=_opt(od, "grasp", Grasp.from_value, w),
        joint=_opt_str(od, "joint", w),
        pose=_opt(od, "pose", Pose.from_value, w),
        states=tuple(states),
        contains=_names(od, "contains", w),
    )


def _obstacle_from(i: int, bv: Any) -> Obstacle:
    w = f"obstacles[{i}]"
    bd = _mapping(bv, w)
    _no_unknown_keys(bd, {"name", "pose", "box", "model", "params"}, w)
    if "pose" not in bd:
        raise _fail(f"{w} ({_shown(bd.get('name'))})", "missing 'pose'")
    return Obstacle(
        name=bd.get("name"),
        pose=Pose.from_value(bd["pose"], f"{w}.pose"),
        box=_opt(bd, "box", lambda v, where: _vector(v, 3, where), w),  # type: ignore[arg-type]
        model=_opt_str(bd, "model", w),
        params=_params(bd, w),
    )


def _from_dict(data: Any) -> TaskSpec:
    d = _mapping(data, "task")
    _no_unknown_keys(d, {"name", "description", "robot", "objects", "places", "obstacles", "blocked",
                         "initial", "goal", "goal_robot", "grasp_stages"}, "task")
    name = d.get("name")
    if name is None or name == "":
        raise _fail("task", "missing 'name'")
    if not isinstance(name, str):
        raise _fail("task", f"'name' must be a string, got {brief(name)} (quote it: name: \"123\")")
    return TaskSpec(
        name=name,
        description=d.get("description", "") or "",
        robot=_robot_from(d),
        objects=tuple(_object_from(i, v) for i, v in enumerate(_list(d, "objects", ""))),
        places=tuple(_place_from(i, v) for i, v in enumerate(_list(d, "places", ""))),
        obstacles=tuple(_obstacle_from(i, v) for i, v in enumerate(_list(d, "obstacles", ""))),
        blocked=_names(d, "blocked", ""),
        initial={_key(k): v for k, v in _mapping(d.get("initial", {}) or {}, "initial").items()},
        goal={_key(k): v for k, v in _mapping(d.get("goal", {}) or {}, "goal").items()},
        goal_robot=_opt_str(d, "goal_robot", "task"),
        grasp_stages=_grasp_stages(d.get("grasp_stages")),
    )


#: The distances a task's ``grasp_stages`` may set (m): pre-grasp approach, lift, pre-place height,
#: retreat (:mod:`vkc_up.motion.kinds.grasp_stages`).
GRASP_STAGE_KEYS = ("approach", "lift", "lower", "retreat")


def _grasp_stages(value: Any) -> dict[str, float]:
    if value is None:
        return {}
    d = _mapping(value, "grasp_stages")
    _no_unknown_keys(d, set(GRASP_STAGE_KEYS), "grasp_stages")
    out = {}
    for k, v in d.items():
        x = _number(v, f"grasp_stages.{k}")
        if not 0.0 <= x <= 0.5:
            raise _fail(f"grasp_stages.{k}", f"expected a distance in 0..0.5 m, got {brief(v)}")
        out[k] = x
    return out


# ------------------------------------------------------------------------------------------- YAML I/O
#: the largest task file :func:`load_task` reads (a real scene is a few kilobytes).
MAX_TASK_FILE_BYTES = MAX_TASK_BYTES


def _yaml_loader():
    from vkc_up.input_files import strict_yaml_loader

    class _TaskLoader(strict_yaml_loader()):
        """The input files' strict loader (no duplicate, list or merge keys), reading ``1e-3`` as a
        number (as YAML 1.2 does; YAML 1.1 needs a dot and would read text)."""

    _TaskLoader.add_implicit_resolver("tag:yaml.org,2002:float", _NUMBER_TEXT, list("-+0123456789."))
    return _TaskLoader


def _parse_yaml(text: str, path: Path) -> Any:
    import yaml

    try:
        return yaml.load(text, Loader=_yaml_loader())  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise TaskSpecError(f"{path}: malformed YAML{at}: {brief(problem, 200)[1:-1]}") from None
    except RecursionError:
        raise TaskSpecError(f"{path}: the YAML is nested too deeply") from None


def load_task(path: str | Path) -> TaskSpec:
    """Load and validate a task spec from a YAML file.

    Raises:
        TaskSpecError: the file is missing, larger than :data:`MAX_TASK_FILE_BYTES`, is not valid YAML
            (the message gives line and column), or the spec is inconsistent (the message names the entry).
    """
    path = Path(path)
    text = read_text(path, "task", MAX_TASK_FILE_BYTES, TaskSpecError)
    data = _parse_yaml(text, path)
    if data is None:
        raise TaskSpecError(f"{path}: empty task file")
    return TaskSpec.from_dict(_resolve_model_paths(data, path.resolve().parent), source=str(path))


def _resolve_model_paths(data: Any, base_dir: Path) -> Any:
    """``data`` with each object's and obstacle's URDF ``model`` resolved relative to the task
    file's folder (``pybullet_data:`` and ``package://`` references too), so a task runs from any
    working directory; generator names and malformed entries are left for validation to report."""
    from vkc_up.kinematics.urdf_source import resolve_urdf_reference

    if not isinstance(data, Mapping):
        return data
    out = dict(data)
    for key in ("objects", "obstacles"):
        entries = out.get(key)
        if not isinstance(entries, list):
            continue
        resolved = []
        for e in entries:
            model = e.get("model") if isinstance(e, Mapping) else None
            if is_model_file(model):
                e = {**e, "model": str(resolve_urdf_reference(model, base_dir)[0])}
            resolved.append(e)
        out[key] = resolved
    return out


def task_to_yaml(task: TaskSpec) -> str:
    """``task`` as YAML text (the format :func:`load_task` reads); short lists of numbers or names are
    written inline (``xyz: [2.5, 1.0, 0.8]``)."""
    import yaml

    class _Dumper(yaml.SafeDumper):
        pass

    def represent_list(dumper, data):
        inline = all(isinstance(v, (int, float, str)) for v in data) and len(data) <= 8
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=inline)

    _Dumper.add_representer(list, represent_list)
    return yaml.dump(task.to_dict(), Dumper=_Dumper, sort_keys=False, width=110)


def dump_task(task: TaskSpec, path: str | Path) -> None:
    """Write ``task`` as YAML (the format :func:`load_task` reads)."""
    Path(path).write_text(task_to_yaml(task), encoding="utf-8")
