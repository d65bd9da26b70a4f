"""The conventional encoding (paper Table I, non-VKC), built with unified-planning.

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

from unified_planning.model import Fluent, InstantaneousAction, Object, Problem, Variable
from unified_planning.shortcuts import And, BoolType, Equals, Not, Or, UserType

from vkc_up.domains.facts import add_object_facts
from vkc_up.domains.features import Features
from vkc_up.errors import TaskSpecError
from vkc_up.scene.spec import TaskSpec

START_BASE = "base_start"


def base_symbol(state: str) -> str:
    """Name of the pre-sampled base state that reaches object state ``state``."""
    return f"base_{state}"


def build_conventional_problem(task: TaskSpec) -> Problem:
    """Build the conventionally encoded planning problem of ``task``.

    Raises:
        TaskSpecError: if a state has no pre-sampled base pose (``base`` of a place or joint state).
    """
    feats = Features.of(task)
    if task.goal_robot is not None:
        raise TaskSpecError(f"task {task.name!r}: a goal robot configuration ({task.goal_robot}) has no "
                            f"meaning in the conventional encoding, which has base states only")
    missing = [p.name for p in task.places if p.base is None]
    missing += [f"{o.name}.{s.name}" for o in task.objects for s in o.states if s.base is None]
    if missing:
        raise TaskSpecError(f"task {task.name!r}: the conventional encoding needs a pre-sampled base pose "
                            f"('base: [x, y, yaw]') for state(s) {', '.join(missing)}")
    Obj, State, Base = UserType("obj"), UserType("state"), UserType("base")
    pb = Problem(f"{task.name}-conventional".replace("_", "-"))

    def fluent(name: str, **sig) -> Fluent:
        f = Fluent(name, BoolType(), **sig)
        pb.add_fluent(f, default_initial_value=False)
        return f

    robot_at = fluent("robotAt", b=Base)
    obj_conf = fluent("objConf", o=Obj, s=State)
    carry = fluent("carry", o=Obj)
    occupied = fluent("occupied", s=State)
    able = fluent("AbleToPick")
    reachable = fluent("Reachable", s=State, b=Base)
    graspable = fluent("Graspable", o=Obj)
    rigid = fluent("RigidObj", o=Obj)
    arti = fluent("ArtiObj", o=Obj)
    tool = fluent("ToolObj", o=Obj)
    valid = fluent("ValidState", o=Obj, s=State) if feats.valid_states else None
    if feats.tools:
        has_tool = fluent("HasTool")
        tool_reachable = fluent("ToolReachable", s=State)
        xy_plane = fluent("XYPlane", s=State)
    if feats.containers or feats.articulated:
        open_state = fluent("OpenState", s=State)
    if feats.containers:
        contain = fluent("ContainSpace", o=Obj, s=State)
        accessible = fluent("Accessible", s=State)

    move = InstantaneousAction("move", frm=Base, to=Base)
    frm, to = move.parameters
    move.add_precondition(robot_at(frm))
    move.add_precondition(Not(Equals(frm, to)))
    move.add_effect(robot_at(to), True)
    move.add_effect(robot_at(frm), False)
    pb.add_action(move)

    pick = InstantaneousAction("pick", o=Obj, s=State, b=Base)
    o, s, b = pick.parameters
    pick.add_precondition(robot_at(b))
    pick.add_precondition(reachable(s, b))
    pick.add_precondition(obj_conf(o, s))
    pick.add_precondition(able())
    pick.add_precondition(graspable(o))
    if feats.articulated:
        pick.add_precondition(Not(arti(o)))
    if feats.containers:
        pick.add_precondition(accessible(s))
    if feats.tools:
        pick.add_precondition(Or(Not(tool_reachable(s)), has_tool()))
        pick.add_precondition(Or(Not(has_tool()), rigid(o)))
        pick.add_precondition(Or(Not(has_tool()), xy_plane(s)))
    pick.add_effect(carry(o), True)
    pick.add_effect(obj_conf(o, s), False)
    pick.add_effect(occupied(s), False)
    if feats.tools:
        pick.add_effect(able(), False, condition=Not(tool(o)))
        pick.add_effect(has_tool(), True, condition=tool(o))
    else:
        pick.add_effect(able(), False)
    pb.add_action(pick)

    place = InstantaneousAction("place", o=Obj, s=State, b=Base)
    o, s, b = place.parameters
    place.add_precondition(robot_at(b))
    place.add_precondition(reachable(s, b))
    place.add_precondition(carry(o))
    place.add_precondition(Not(occupied(s)))
    if valid is not None:
        place.add_precondition(valid(o, s))
    if feats.containers:
        place.add_precondition(accessible(s))
    if feats.tools:
        place.add_precondition(Or(Not(tool_reachable(s)), And(has_tool(), Not(tool(o)))))
        place.add_precondition(Or(Not(tool(o)), able()))
        place.add_precondition(Or(Not(has_tool()), tool(o), xy_plane(s)))
    place.add_effect(carry(o), False)
    place.add_effect(obj_conf(o, s), True)
    place.add_effect(occupied(s), True)
    place.add_effect(able(), True)
    if feats.tools:
        place.add_effect(has_tool(), False, condition=tool(o))
    pb.add_action(place)

    if feats.articulated:
        for name, opening in (("open", True), ("close", False)):
            act = InstantaneousAction(name, o=Obj, frm=State, to=State, b=Base)
            o, s1, s2, b = act.parameters
            act.add_precondition(robot_at(b))
            act.add_precondition(reachable(s1, b))
            act.add_precondition(arti(o))
            act.add_precondition(graspable(o))
            act.add_precondition(obj_conf(o, s1))
            act.add_precondition(valid(o, s2))
            act.add_precondition(Not(occupied(s2)))
            act.add_precondition(able())
            if feats.tools:
                act.add_precondition(Not(has_tool()))
            if opening:
                act.add_precondition(open_state(s2))
                act.add_precondition(Not(open_state(s1)))
            else:
                act.add_precondition(open_state(s1))
                act.add_precondition(Not(open_state(s2)))
            act.add_effect(obj_conf(o, s1), False)
            act.add_effect(occupied(s1), False)
            act.add_effect(obj_conf(o, s2), True)
            act.add_effect(occupied(s2), True)
            if feats.containers:
                x = Variable("x", State)
                act.add_effect(accessible(x), opening, condition=contain(o, x), forall=[x])
            pb.add_action(act)

    # ---------------------------------------------------------------------------------- objects
    objs = {ob.name: Object(ob.name, Obj) for ob in task.objects}
    states = {name: Object(name, State) for name in task.state_symbols()}
    bases = {START_BASE: Object(START_BASE, Base)}
    bases.update({base_symbol(name): Object(base_symbol(name), Base) for name in task.state_symbols()})
    pb.add_objects(objs.values())
    pb.add_objects(states.values())
    pb.add_objects(bases.values())

    # ---------------------------------------------------------------------------------- init
    pb.set_initial_value(robot_at(bases[START_BASE]), True)
    pb.set_initial_value(able(), True)
    for name in task.state_symbols():
        pb.set_initial_value(reachable(states[name], bases[base_symbol(name)]), True)
    add_object_facts(pb, task, objs, states)
    return pb
