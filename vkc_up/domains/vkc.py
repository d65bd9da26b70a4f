"""The VKC encoding (paper Section IV and Table I), built as a :class:`~vkc_up.domains.lifted.TaskModel`.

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

from types import SimpleNamespace

from vkc_up.domains.facts import add_object_facts
from vkc_up.domains.features import Features
from vkc_up.domains.lifted import And, Equals, TaskModel, Not, Or, Param
from vkc_up.scene.spec import TaskSpec

ROBOT = "vkc"
START_CONFIG = "start"


def build_vkc_problem(task: TaskSpec):
    """Build the VKC-encoded planning problem of ``task`` as a unified-planning ``Problem``
    (:func:`vkc_model` converted by :func:`~vkc_up.domains.lifted_up.to_up`)."""
    from vkc_up.domains.lifted_up import to_up

    return to_up(vkc_model(task))


def vkc_model(task: TaskSpec) -> TaskModel:
    """The VKC-encoded planning task of ``task``.

    Args:
        task: a validated task spec.

    Returns:
        A :class:`TaskModel` named ``<task>-vkc`` whose goal is every goal entry's ``objConf`` (and
        ``vkcState`` if the task sets a goal robot configuration).
    """
    feats = Features.of(task)
    types = SimpleNamespace(vkc="chain", obj="obj", state="state", config="config")
    pb = TaskModel(f"{task.name}-vkc".replace("_", "-"))
    f = _add_fluents(pb, feats, types)
    _add_pick(pb, f, feats, types)
    _add_place(pb, f, feats, types)
    if feats.configs:
        goto = pb.add_action("goto-vkc", r=types.vkc, frm=types.config, to=types.config)
        r, frm, to = goto.parameters
        goto.add_precondition(f.vkc_state(r, frm))
        goto.add_precondition(Not(Equals(frm, to)))
        goto.add_effect(f.vkc_state(r, to), True)
        goto.add_effect(f.vkc_state(r, frm), False)

    pb.add_objects([ROBOT], types.vkc)
    pb.add_objects([ob.name for ob in task.objects], types.obj)
    pb.add_objects(task.state_symbols(), types.state)
    if feats.configs:
        pb.add_objects([START_CONFIG, *task.robot.configs], types.config)
        pb.add_init(f.vkc_state(ROBOT, START_CONFIG))

    pb.add_init(f.free(ROBOT))
    add_object_facts(pb, task, grasp_args=(ROBOT,))
    if task.goal_robot is not None:
        pb.add_goal(f.vkc_state(ROBOT, task.goal_robot))
    return pb


def _add_fluents(pb: TaskModel, feats: Features, types) -> SimpleNamespace:
    """Declare the predicates (false by default) in the order the PDDL export lists them."""
    Vkc, Obj, State = types.vkc, types.obj, types.state
    fluent = pb.add_predicate

    f = SimpleNamespace(
        obj_conf=fluent("objConf", o=Obj, s=State), free=fluent("free", v=Vkc),
        carry=fluent("carry", o=Obj, v=Vkc), occupied=fluent("occupied", s=State),
        carried=fluent("Carried", o=Obj), graspable=fluent("Graspable", o=Obj, v=Vkc),
        rigid=fluent("RigidObj", o=Obj),
    )
    fluent("ArtiObj", o=Obj)  # set by add_object_facts; no action of this encoding tests it
    f.tool = fluent("ToolObj", o=Obj)
    f.valid = fluent("ValidState", o=Obj, s=State) if feats.valid_states else None
    if feats.tools:
        f.tool_reachable = fluent("ToolReachable", s=State)
        f.xy_plane = fluent("XYPlane", s=State)
        f.tool_held = fluent("toolHeld", v=Vkc)
    if feats.containers:
        f.contain = fluent("ContainSpace", o=Obj, s=State)
        f.open_state = fluent("OpenState", s=State)
        f.accessible = fluent("Accessible", s=State)
    if feats.configs:
        f.vkc_state = fluent("vkcState", r=Vkc, q=types.config)
    return f


def _add_pick(pb: TaskModel, f, feats: Features, types) -> None:
    pick = pb.add_action("pick-vkc", o=types.obj, s=types.state, v=types.vkc)
    o, s, v = pick.parameters
    pick.add_precondition(f.obj_conf(o, s))
    pick.add_precondition(f.free(v))
    pick.add_precondition(f.graspable(o, v))
    if feats.containers:
        pick.add_precondition(f.accessible(s))
    if feats.tools:
        pick.add_precondition(Or(Not(f.tool_reachable(s)), f.tool_held(v)))
        pick.add_precondition(Or(Not(f.tool_held(v)), f.rigid(o)))
        pick.add_precondition(Or(Not(f.tool_held(v)), f.xy_plane(s)))
    pick.add_effect(f.carry(o, v), True)
    pick.add_effect(f.carried(o), True)
    pick.add_effect(f.obj_conf(o, s), False)
    pick.add_effect(f.occupied(s), False)
    if feats.tools:
        pick.add_effect(f.free(v), False, condition=Not(f.tool(o)))
        pick.add_effect(f.tool_held(v), True, condition=f.tool(o))
    else:
        pick.add_effect(f.free(v), False)
    if feats.containers:
        x = Param("x", types.state)
        pick.add_effect(f.accessible(x), False, condition=f.contain(o, x), forall=[x])


def _add_place(pb: TaskModel, f, feats: Features, types) -> None:
    place = pb.add_action("place-vkc", o=types.obj, s=types.state, v=types.vkc)
    o, s, v = place.parameters
    place.add_precondition(f.carry(o, v))
    place.add_precondition(Not(f.occupied(s)))
    if f.valid is not None:
        place.add_precondition(f.valid(o, s))
    if feats.containers:
        place.add_precondition(f.accessible(s))
    if feats.tools:
        place.add_precondition(Or(Not(f.tool_reachable(s)), And(f.tool_held(v), Not(f.tool(o)))))
        place.add_precondition(Or(Not(f.tool(o)), f.free(v)))
        place.add_precondition(Or(Not(f.tool_held(v)), f.tool(o), f.xy_plane(s)))
    place.add_effect(f.carry(o, v), False)
    place.add_effect(f.carried(o), False)
    place.add_effect(f.obj_conf(o, s), True)
    place.add_effect(f.occupied(s), True)
    place.add_effect(f.free(v), True)
    if feats.tools:
        place.add_effect(f.tool_held(v), False, condition=f.tool(o))
    if feats.containers:
        x = Param("x", types.state)
        place.add_effect(f.accessible(x), True, condition=And(f.contain(o, x), f.open_state(s)), forall=[x])
