"""The conventional encoding (paper Table I, non-VKC), built as a :class:`~vkc_up.domains.lifted.TaskModel`.

Base and arm are separate: the robot base is at one of a finite set of pre-sampled *base states*
(``base_start`` plus one ``base_<state>`` per object state, from the task's ``base`` poses), and an
object state can be manipulated only from a base state that reaches it (``Reachable(s, b)``).

``move(?from ?to - base)``
    pre ``robotAt(from)``, ``from != to``; eff ``robotAt(to)``, ``not robotAt(from)``.
``pick(?o - obj ?s - state ?b - base)``
    pre ``robotAt(b)``, ``Reachable(s, b)``, ``objConf(o, s)``, ``AbleToPick``, ``Graspable(o)``;
    eff ``carry(o)``, ``not objConf(o, s)``, ``not occupied(s)``, ``not AbleToPick``.
``place(?o - obj ?s - state ?b - base)``
    pre ``robotAt(b)``, ``Reachable(s, b)``, ``carry(o)``, ``not occupied(s)``;
    eff ``not carry(o)``, ``objConf(o, s)``, ``occupied(s)``, ``AbleToPick``.
``open(?o - obj ?from ?to - state ?b - base)`` / ``close(...)`` (only for tasks with articulated objects)
    move an articulated object from joint state ``from`` to ``to`` (``OpenState(to)`` for open,
    ``OpenState(from)`` for close) in one action, robot at a base state reaching ``from``, hand empty.

Table I's ``HasTool`` and ``AbleToPick`` are kept as nullary dynamic fluents (a tool is in hand; the arm
can grasp now): a base-state argument would add ground atoms without adding information. Table I gives
``open``/``close`` as ``(o, s1, s2)``; with named joint states the source state is a parameter too.

The tool and container extensions are the same as in :mod:`vkc_up.domains.vkc` (``ToolObj``,
``ToolReachable``, ``XYPlane``, ``ContainSpace``, ``OpenState``, ``Accessible``), so both encodings
describe the same physical task and reach the same object configurations.
"""

from __future__ import annotations

from types import SimpleNamespace

from vkc_up.domains.facts import add_object_facts
from vkc_up.domains.features import Features
from vkc_up.domains.lifted import And, Equals, TaskModel, Not, Or, Param
from vkc_up.errors import TaskSpecError
from vkc_up.scene.spec import TaskSpec

START_BASE = "base_start"


def base_symbol(state: str) -> str:
    """Name of the pre-sampled base state that reaches object state ``state``."""
    return f"base_{state}"


def build_conventional_problem(task: TaskSpec):
    """Build the conventionally encoded planning problem of ``task`` as a unified-planning ``Problem``
    (:func:`conventional_model` converted by :func:`~vkc_up.domains.lifted_up.to_up`).

    Raises:
        TaskSpecError: as :func:`conventional_model`.
    """
    from vkc_up.domains.lifted_up import to_up

    return to_up(conventional_model(task))


def conventional_model(task: TaskSpec) -> TaskModel:
    """The conventionally encoded planning task of ``task``.

    Raises:
        TaskSpecError: if a state has no pre-sampled base pose (``base`` of a place or joint state).
    """
    feats = Features.of(task)
    _check_task(task)
    types = SimpleNamespace(obj="obj", state="state", base="base")
    pb = TaskModel(f"{task.name}-conventional".replace("_", "-"))
    f = _add_fluents(pb, feats, types)
    _add_move(pb, f, types)
    _add_pick(pb, f, feats, types)
    _add_place(pb, f, feats, types)
    if feats.articulated:
        for name, opening in (("open", True), ("close", False)):
            _add_articulation(pb, f, feats, types, name, opening)

    states = task.state_symbols()
    pb.add_objects([ob.name for ob in task.objects], types.obj)
    pb.add_objects(states, types.state)
    pb.add_objects([START_BASE, *(base_symbol(name) for name in states)], types.base)

    pb.add_init(f.robot_at(START_BASE))
    pb.add_init(f.able())
    for name in states:
        pb.add_init(f.reachable(name, base_symbol(name)))
    add_object_facts(pb, task)
    return pb


def _check_task(task: TaskSpec) -> None:
    if task.goal_robot is not None:
        raise TaskSpecError(f"task {task.name!r}: a goal robot configuration ({task.goal_robot}) has no "
                            f"meaning in the conventional encoding, which has base states only")
    missing = [p.name for p in task.places if p.base is None]
    missing += [f"{o.name}.{s.name}" for o in task.objects for s in o.states if s.base is None]
    if missing:
        raise TaskSpecError(f"task {task.name!r}: the conventional encoding needs a pre-sampled base pose "
                            f"('base: [x, y, yaw]') for state(s) {', '.join(missing)}")


def _add_fluents(pb: TaskModel, feats: Features, types) -> SimpleNamespace:
    """Declare the predicates (false by default) in the order the PDDL export lists them."""
    Obj, State, Base = types.obj, types.state, types.base
    fluent = pb.add_predicate

    f = SimpleNamespace(
        robot_at=fluent("robotAt", b=Base), obj_conf=fluent("objConf", o=Obj, s=State),
        carry=fluent("carry", o=Obj), occupied=fluent("occupied", s=State), able=fluent("AbleToPick"),
        reachable=fluent("Reachable", s=State, b=Base), graspable=fluent("Graspable", o=Obj),
        rigid=fluent("RigidObj", o=Obj), arti=fluent("ArtiObj", o=Obj), tool=fluent("ToolObj", o=Obj),
    )
    f.valid = fluent("ValidState", o=Obj, s=State) if feats.valid_states else None
    if feats.tools:
        f.has_tool = fluent("HasTool")
        f.tool_reachable = fluent("ToolReachable", s=State)
        f.xy_plane = fluent("XYPlane", s=State)
    if feats.containers or feats.articulated:
        f.open_state = fluent("OpenState", s=State)
    if feats.containers:
        f.contain = fluent("ContainSpace", o=Obj, s=State)
        f.accessible = fluent("Accessible", s=State)
    return f


def _add_move(pb: TaskModel, f, types) -> None:
    move = pb.add_action("move", frm=types.base, to=types.base)
    frm, to = move.parameters
    move.add_precondition(f.robot_at(frm))
    move.add_precondition(Not(Equals(frm, to)))
    move.add_effect(f.robot_at(to), True)
    move.add_effect(f.robot_at(frm), False)


def _add_pick(pb: TaskModel, f, feats: Features, types) -> None:
    pick = pb.add_action("pick", o=types.obj, s=types.state, b=types.base)
    o, s, b = pick.parameters
    pick.add_precondition(f.robot_at(b))
    pick.add_precondition(f.reachable(s, b))
    pick.add_precondition(f.obj_conf(o, s))
    pick.add_precondition(f.able())
    pick.add_precondition(f.graspable(o))
    if feats.articulated:
        pick.add_precondition(Not(f.arti(o)))
    if feats.containers:
        pick.add_precondition(f.accessible(s))
    if feats.tools:
        pick.add_precondition(Or(Not(f.tool_reachable(s)), f.has_tool()))
        pick.add_precondition(Or(Not(f.has_tool()), f.rigid(o)))
        pick.add_precondition(Or(Not(f.has_tool()), f.xy_plane(s)))
    pick.add_effect(f.carry(o), True)
    pick.add_effect(f.obj_conf(o, s), False)
    pick.add_effect(f.occupied(s), False)
    if feats.tools:
        pick.add_effect(f.able(), False, condition=Not(f.tool(o)))
        pick.add_effect(f.has_tool(), True, condition=f.tool(o))
    else:
        pick.add_effect(f.able(), False)


def _add_place(pb: TaskModel, f, feats: Features, types) -> None:
    place = pb.add_action("place", o=types.obj, s=types.state, b=types.base)
    o, s, b = place.parameters
    place.add_precondition(f.robot_at(b))
    place.add_precondition(f.reachable(s, b))
    place.add_precondition(f.carry(o))
    place.add_precondition(Not(f.occupied(s)))
    if f.valid is not None:
        place.add_precondition(f.valid(o, s))
    if feats.containers:
        place.add_precondition(f.accessible(s))
    if feats.tools:
        place.add_precondition(Or(Not(f.tool_reachable(s)), And(f.has_tool(), Not(f.tool(o)))))
        place.add_precondition(Or(Not(f.tool(o)), f.able()))
        place.add_precondition(Or(Not(f.has_tool()), f.tool(o), f.xy_plane(s)))
    place.add_effect(f.carry(o), False)
    place.add_effect(f.obj_conf(o, s), True)
    place.add_effect(f.occupied(s), True)
    place.add_effect(f.able(), True)
    if feats.tools:
        place.add_effect(f.has_tool(), False, condition=f.tool(o))


def _add_articulation(pb: TaskModel, f, feats: Features, types, name: str, opening: bool) -> None:
    """``open`` or ``close``: move an articulated object from joint state ``frm`` to ``to``."""
    act = pb.add_action(name, o=types.obj, frm=types.state, to=types.state, b=types.base)
    o, s1, s2, b = act.parameters
    act.add_precondition(f.robot_at(b))
    act.add_precondition(f.reachable(s1, b))
    act.add_precondition(f.arti(o))
    act.add_precondition(f.graspable(o))
    act.add_precondition(f.obj_conf(o, s1))
    act.add_precondition(f.valid(o, s2))
    act.add_precondition(Not(f.occupied(s2)))
    act.add_precondition(f.able())
    if feats.tools:
        act.add_precondition(Not(f.has_tool()))
    if opening:
        act.add_precondition(f.open_state(s2))
        act.add_precondition(Not(f.open_state(s1)))
    else:
        act.add_precondition(f.open_state(s1))
        act.add_precondition(Not(f.open_state(s2)))
    act.add_effect(f.obj_conf(o, s1), False)
    act.add_effect(f.occupied(s1), False)
    act.add_effect(f.obj_conf(o, s2), True)
    act.add_effect(f.occupied(s2), True)
    if feats.containers:
        x = Param("x", types.state)
        act.add_effect(f.accessible(x), opening, condition=f.contain(o, x), forall=[x])
