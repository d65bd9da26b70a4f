"""The VKC encoding (paper Section IV and Table I), built with unified-planning.

Base, arm and held object form one chain, the object ``vkc`` of type ``chain`` (a type may not share
the object's name in UP), so there are no base poses and no ``move``:

``pick-vkc(?o - obj ?s - state ?v - chain)``
    pre ``objConf(o, s)``, ``free(v)``, ``Graspable(o, v)``;
    eff ``carry(o, v)``, ``Carried(o)``, ``not objConf(o, s)``, ``not occupied(s)``, ``not free(v)``.
``place-vkc(?o - obj ?s - state ?v - chain)``
    pre ``carry(o, v)``, ``not occupied(s)``;
    eff ``not carry(o, v)``, ``not Carried(o)``, ``objConf(o, s)``, ``occupied(s)``, ``free(v)``.
``goto-vkc(?r - chain ?from ?to - config)`` (only when the task names robot configurations)
    pre ``vkcState(r, from)``, ``from != to``; eff ``vkcState(r, to)``, ``not vkcState(r, from)``.

A *state* is a place (a named pose) or an articulated object's named joint value (``cabinet0_opened``):
opening a cabinet is ``pick-vkc cabinet0 cabinet0_closed vkc`` then ``place-vkc cabinet0 cabinet0_opened
vkc`` — the chain then includes the door joint and the motion side drives it to the target value.

Extensions, emitted only when a task needs them (:mod:`vkc_up.domains.features`):

- ``ValidState(o, s)`` (static): ``o`` may be at ``s`` (articulated objects only at their own joint
  states; places' ``accepts`` lists). Extra precondition of ``place-vkc``.
- Tools (``ToolObj(o)``, ``RigidObj(o)``, ``ToolReachable(s)``, ``XYPlane(s)``, dynamic ``toolHeld(v)``):
  picking a tool keeps ``free(v)`` true — the chain's tip is now the tool, which can take one rigid
  object *through* it (the cube is picked through the stick, as in the authors' plan). Through a tool
  only rigid objects are taken, only from and to places on the floor (``XYPlane``); ``ToolReachable``
  places (under a table) are reached only through a tool; a tool is put down only when nothing hangs
  from it.
- Containers (``ContainSpace(o, s)``, ``OpenState(s)``, dynamic ``Accessible(s)``): a contained place is
  accessible only while its articulated container rests at an opening joint state; picking the container
  makes its places inaccessible, placing it at an opening state makes them accessible again.
"""

from __future__ import annotations

from unified_planning.model import Fluent, InstantaneousAction, Object, Problem, Variable
from unified_planning.shortcuts import And, BoolType, Equals, Not, Or, UserType

from vkc_up.domains.facts import add_object_facts
from vkc_up.domains.features import Features
from vkc_up.scene.spec import TaskSpec

ROBOT = "vkc"
START_CONFIG = "start"


def build_vkc_problem(task: TaskSpec) -> Problem:
    """Build the VKC-encoded planning problem of ``task``.

    Args:
        task: a validated task spec.

    Returns:
        A :class:`unified_planning.model.Problem` named ``<task>-vkc`` whose goal is every goal entry's
        ``objConf`` (and ``vkcState`` if the task sets a goal robot configuration).
    """
    feats = Features.of(task)
    Vkc, Obj, State = UserType("chain"), UserType("obj"), UserType("state")
    pb = Problem(f"{task.name}-vkc".replace("_", "-"))

    def fluent(name: str, **sig) -> Fluent:
        f = Fluent(name, BoolType(), **sig)
        pb.add_fluent(f, default_initial_value=False)
        return f

    obj_conf = fluent("objConf", o=Obj, s=State)
    free = fluent("free", v=Vkc)
    carry = fluent("carry", o=Obj, v=Vkc)
    occupied = fluent("occupied", s=State)
    carried = fluent("Carried", o=Obj)
    graspable = fluent("Graspable", o=Obj, v=Vkc)
    rigid = fluent("RigidObj", o=Obj)
    fluent("ArtiObj", o=Obj)  # set by add_object_facts; no action of this encoding tests it
    tool = fluent("ToolObj", o=Obj)
    valid = fluent("ValidState", o=Obj, s=State) if feats.valid_states else None
    if feats.tools:
        tool_reachable = fluent("ToolReachable", s=State)
        xy_plane = fluent("XYPlane", s=State)
        tool_held = fluent("toolHeld", v=Vkc)
    if feats.containers:
        contain = fluent("ContainSpace", o=Obj, s=State)
        open_state = fluent("OpenState", s=State)
        accessible = fluent("Accessible", s=State)

    # ---------------------------------------------------------------------------------- actions
    pick = InstantaneousAction("pick-vkc", o=Obj, s=State, v=Vkc)
    o, s, v = pick.parameters
    pick.add_precondition(obj_conf(o, s))
    pick.add_precondition(free(v))
    pick.add_precondition(graspable(o, v))
    if feats.containers:
        pick.add_precondition(accessible(s))
    if feats.tools:
        pick.add_precondition(Or(Not(tool_reachable(s)), tool_held(v)))
        pick.add_precondition(Or(Not(tool_held(v)), rigid(o)))
        pick.add_precondition(Or(Not(tool_held(v)), xy_plane(s)))
    pick.add_effect(carry(o, v), True)
    pick.add_effect(carried(o), True)
    pick.add_effect(obj_conf(o, s), False)
    pick.add_effect(occupied(s), False)
    if feats.tools:
        pick.add_effect(free(v), False, condition=Not(tool(o)))
        pick.add_effect(tool_held(v), True, condition=tool(o))
    else:
        pick.add_effect(free(v), False)
    if feats.containers:
        x = Variable("x", State)
        pick.add_effect(accessible(x), False, condition=contain(o, x), forall=[x])
    pb.add_action(pick)

    place = InstantaneousAction("place-vkc", o=Obj, s=State, v=Vkc)
    o, s, v = place.parameters
    place.add_precondition(carry(o, v))
    place.add_precondition(Not(occupied(s)))
    if valid is not None:
        place.add_precondition(valid(o, s))
    if feats.containers:
        place.add_precondition(accessible(s))
    if feats.tools:
        place.add_precondition(Or(Not(tool_reachable(s)), And(tool_held(v), Not(tool(o)))))
        place.add_precondition(Or(Not(tool(o)), free(v)))
        place.add_precondition(Or(Not(tool_held(v)), tool(o), xy_plane(s)))
    place.add_effect(carry(o, v), False)
    place.add_effect(carried(o), False)
    place.add_effect(obj_conf(o, s), True)
    place.add_effect(occupied(s), True)
    place.add_effect(free(v), True)
    if feats.tools:
        place.add_effect(tool_held(v), False, condition=tool(o))
    if feats.containers:
        x = Variable("x", State)
        place.add_effect(accessible(x), True, condition=And(contain(o, x), open_state(s)), forall=[x])
    pb.add_action(place)

    if feats.configs:
        Config = UserType("config")
        vkc_state = fluent("vkcState", r=Vkc, q=Config)
        goto = InstantaneousAction("goto-vkc", r=Vkc, frm=Config, to=Config)
        r, frm, to = goto.parameters
        goto.add_precondition(vkc_state(r, frm))
        goto.add_precondition(Not(Equals(frm, to)))
        goto.add_effect(vkc_state(r, to), True)
        goto.add_effect(vkc_state(r, frm), False)
        pb.add_action(goto)

    # ---------------------------------------------------------------------------------- objects
    robot = Object(ROBOT, Vkc)
    pb.add_object(robot)
    objs = {ob.name: Object(ob.name, Obj) for ob in task.objects}
    states = {name: Object(name, State) for name in task.state_symbols()}
    pb.add_objects(objs.values())
    pb.add_objects(states.values())
    if feats.configs:
        configs = {START_CONFIG: Object(START_CONFIG, Config)}
        configs.update({name: Object(name, Config) for name in task.robot.configs})
        pb.add_objects(configs.values())
        pb.set_initial_value(vkc_state(robot, configs[START_CONFIG]), True)

    # ---------------------------------------------------------------------------------- init
    pb.set_initial_value(free(robot), True)
    add_object_facts(pb, task, objs, states, grasp_args=(robot,))

    # ---------------------------------------------------------------------------------- goal
    if task.goal_robot is not None:
        pb.add_goal(vkc_state(robot, configs[task.goal_robot]))
    return pb
