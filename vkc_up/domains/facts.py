"""Initial facts and goal about the objects and their states, shared by both encodings.

Both encodings describe one physical task, so what they say about the objects is the same: where each
object is (``objConf``, ``occupied``), what it is (``RigidObj`` / ``ToolObj`` / ``ArtiObj``,
``Graspable``), which states it may take (``ValidState``), what it contains and which of its joint
states opens it (``ContainSpace``, ``OpenState``), which places only a tool reaches or lie on the floor
(``ToolReachable``, ``XYPlane``), which places are accessible now (``Accessible``), and the goal
``objConf`` atoms. Each fact is set only when its predicate is part of the task (the builders declare
a predicate only for tasks that use it), so the predicates are looked up by name on the task.
"""

from __future__ import annotations

from vkc_up.domains.lifted import TaskModel
from vkc_up.scene.spec import TaskSpec

_KIND_FLUENT = {"rigid": "RigidObj", "tool": "ToolObj", "articulated": "ArtiObj"}


def add_object_facts(pb: TaskModel, task: TaskSpec, grasp_args: tuple[str, ...] = ()) -> None:
    """Set the object facts of ``task`` as initial atoms of ``pb`` and add its object goals.

    Args:
        pb: the task model, its predicates already declared; objects and states are named as in ``task``.
        task: the task spec.
        grasp_args: extra arguments of ``Graspable`` after the object (the VKC encoding's robot).
    """
    fl = pb.predicate
    obj_conf, occupied = fl("objConf"), fl("occupied")
    graspable = fl("Graspable")
    kind_fluent = {kind: fl(name) for kind, name in _KIND_FLUENT.items() if pb.has_predicate(name)}
    for ob in task.objects:
        here = task.state_symbol(ob.name, task.initial[ob.name])
        pb.add_init(obj_conf(ob.name, here))
        pb.add_init(occupied(here))
        if ob.graspable:
            pb.add_init(graspable(ob.name, *grasp_args))
        pb.add_init(kind_fluent[ob.kind](ob.name))
        _state_facts(pb, task, ob)
    for b in task.blocked:
        pb.add_init(occupied(b))
    _place_facts(pb, task)
    for obj_name, state in task.goal.items():
        pb.add_goal(obj_conf(obj_name, task.state_symbol(obj_name, state)))


def _state_facts(pb: TaskModel, task: TaskSpec, ob) -> None:
    """The facts relating object ``ob`` to states: valid, contained, open."""
    has, fl = pb.has_predicate, pb.predicate
    if has("ValidState"):
        if ob.kind == "articulated":
            for js in ob.states:
                pb.add_init(fl("ValidState")(ob.name, f"{ob.name}_{js.name}"))
        else:
            for p in task.places:
                if task.accepts(p, ob):
                    pb.add_init(fl("ValidState")(ob.name, p.name))
    if has("ContainSpace"):
        for c in ob.contains:
            pb.add_init(fl("ContainSpace")(ob.name, c))
    if has("OpenState"):
        for js in ob.states:
            if js.opens:
                pb.add_init(fl("OpenState")(f"{ob.name}_{js.name}"))


def _place_facts(pb: TaskModel, task: TaskSpec) -> None:
    """The facts of places (tool-only, on the floor) and which states are accessible initially."""
    has, fl = pb.has_predicate, pb.predicate
    for p in task.places:
        if p.tool_only and has("ToolReachable"):
            pb.add_init(fl("ToolReachable")(p.name))
        if p.on_floor and has("XYPlane"):
            pb.add_init(fl("XYPlane")(p.name))
    if has("Accessible"):
        for name in task.state_symbols():
            container = task.container_of(name)
            if container is None or container.state(task.initial[container.name]).opens:
                pb.add_init(fl("Accessible")(name))
