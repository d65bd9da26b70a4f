"""Initial facts and goal about the objects and their states, shared by both encodings.

Both encodings describe one physical task, so what they say about the objects is the same: where each
object is (``objConf``, ``occupied``), what it is (``RigidObj`` / ``ToolObj`` / ``ArtiObj``,
``Graspable``), which states it may take (``ValidState``), what it contains and which of its joint
states opens it (``ContainSpace``, ``OpenState``), which places only a tool reaches or lie on the floor
(``ToolReachable``, ``XYPlane``), which places are accessible now (``Accessible``), and the goal
``objConf`` atoms. Each fact is set only when its fluent is part of the problem (the builders declare
a fluent only for tasks that use it), so the fluents are looked up by name on the problem.
"""

from __future__ import annotations

from typing import Mapping

from vkc_up.scene.spec import TaskSpec

_KIND_FLUENT = {"rigid": "RigidObj", "tool": "ToolObj", "articulated": "ArtiObj"}


def add_object_facts(pb, task: TaskSpec, objs: Mapping, states: Mapping, grasp_args: tuple = ()) -> None:
    """Set the object facts of ``task`` as initial values of ``pb`` and add its object goals.

    Args:
        pb: the unified-planning problem, its fluents already declared.
        task: the task spec.
        objs: object name -> UP object; states: state symbol -> UP object.
        grasp_args: extra arguments of ``Graspable`` after the object (the VKC encoding's robot).
    """
    has, fl = pb.has_fluent, pb.fluent
    # Expressions of the objects and the fluents made once (UP promotes every argument on every call).
    em = pb.environment.expression_manager
    objs = {k: em.ObjectExp(v) for k, v in objs.items()}
    states = {k: em.ObjectExp(v) for k, v in states.items()}
    grasp_args = tuple(em.ObjectExp(a) if not hasattr(a, "node_type") else a for a in grasp_args)
    obj_conf, occupied = fl("objConf"), fl("occupied")
    graspable = fl("Graspable")
    kind_fluent = {kind: fl(name) for kind, name in _KIND_FLUENT.items() if has(name)}
    for ob in task.objects:
        o = objs[ob.name]
        here = states[task.state_symbol(ob.name, task.initial[ob.name])]
        pb.set_initial_value(obj_conf(o, here), True)
        pb.set_initial_value(occupied(here), True)
        if ob.graspable:
            pb.set_initial_value(graspable(o, *grasp_args), True)
        pb.set_initial_value(kind_fluent[ob.kind](o), True)
        _state_facts(pb, task, ob, o, states)
    for b in task.blocked:
        pb.set_initial_value(occupied(states[b]), True)
    _place_facts(pb, task, states)
    for obj_name, state in task.goal.items():
        pb.add_goal(obj_conf(objs[obj_name], states[task.state_symbol(obj_name, state)]))


def _state_facts(pb, task: TaskSpec, ob, o, states: Mapping) -> None:
    """The facts relating object ``ob`` (expression ``o``) to states: valid, contained, open."""
    has, fl = pb.has_fluent, pb.fluent
    if has("ValidState"):
        if ob.kind == "articulated":
            for js in ob.states:
                pb.set_initial_value(fl("ValidState")(o, states[f"{ob.name}_{js.name}"]), True)
        else:
            for p in task.places:
                if task.accepts(p, ob):
                    pb.set_initial_value(fl("ValidState")(o, states[p.name]), True)
    if has("ContainSpace"):
        for c in ob.contains:
            pb.set_initial_value(fl("ContainSpace")(o, states[c]), True)
    if has("OpenState"):
        for js in ob.states:
            if js.opens:
                pb.set_initial_value(fl("OpenState")(states[f"{ob.name}_{js.name}"]), True)


def _place_facts(pb, task: TaskSpec, states: Mapping) -> None:
    """The facts of places (tool-only, on the floor) and which states are accessible initially."""
    has, fl = pb.has_fluent, pb.fluent
    for p in task.places:
        if p.tool_only and has("ToolReachable"):
            pb.set_initial_value(fl("ToolReachable")(states[p.name]), True)
        if p.on_floor and has("XYPlane"):
            pb.set_initial_value(fl("XYPlane")(states[p.name]), True)
    if has("Accessible"):
        for name in task.state_symbols():
            container = task.container_of(name)
            if container is None or container.state(task.initial[container.name]).opens:
                pb.set_initial_value(fl("Accessible")(states[name]), True)
