"""Plans back into the task spec: what each action string means geometrically.

The motion side instantiates each action of a plan from the same :class:`~vkc_up.scene.TaskSpec` the
plan was made from. :func:`parse_plan` turns ``["(pick-vkc stick0 loc_on_table1 vkc)", ...]`` (either
encoding) into :class:`SymbolicAction` records naming the object, its target place or joint state, the
pre-sampled base pose (conventional encoding) and the tool an object is held through::

    >>> from vkc_up.domains import arena, build_problem
    >>> from vkc_up.planners import solve
    >>> task = arena()
    >>> steps = parse_plan(solve(build_problem(task, "vkc"), "fd").plan, task)
    >>> steps[1].verb, steps[1].object.name, steps[1].via.name     # doctest: +SKIP
    ('pick', 'marker0', 'stick0')
"""

from __future__ import annotations

from dataclasses import dataclass

from vkc_up.errors import PlanningError
from vkc_up.plan_text import ActionCall
from vkc_up.scene.spec import BasePose, JointState, ObjectSpec, Place, RobotConfig, TaskSpec

#: PDDL action name -> encoding-neutral verb.
VERBS = {
    "pick-vkc": "pick", "place-vkc": "place", "goto-vkc": "goto",
    "pick": "pick", "place": "place", "move": "move", "open": "open", "close": "close",
}
#: PDDL action name -> number of arguments (the domains' schemas).
ARITY = {"pick-vkc": 3, "place-vkc": 3, "goto-vkc": 3, "pick": 3, "place": 3, "move": 2,
         "open": 4, "close": 4}


@dataclass(frozen=True)
class SymbolicAction:
    """One plan step, resolved against the task spec.

    Attributes:
        index: position in the plan (0-based).
        text: the action string, e.g. ``(pick-vkc ball_3 table_5 vkc)``.
        name: the PDDL action name (``pick-vkc``).
        verb: ``pick``, ``place``, ``goto``, ``move``, ``open`` or ``close``.
        object: the object acted on (None for ``goto`` / ``move``).
        state: the PDDL state the action concerns: where a pick takes the object from, where a place
            puts it, the target joint state of ``open`` / ``close``.
        place: the :class:`Place` if ``state`` is a place.
        joint_state: the :class:`JointState` if ``state`` is an articulated object's joint value.
        from_state: ``open`` / ``close``: the joint state the object leaves.
        base: conventional encoding: the pre-sampled base pose the action is done from (for ``move``: the
            destination); None in the VKC encoding, where the base pose is left to the motion planner.
        config: ``goto-vkc``: the target robot configuration (None for the start configuration).
        via: the tool the object is held through (a pick or place while a tool is in the hand).
    """

    index: int
    text: str
    name: str
    verb: str
    object: ObjectSpec | None = None
    state: str | None = None
    place: Place | None = None
    joint_state: JointState | None = None
    from_state: JointState | None = None
    base: BasePose | None = None
    config: RobotConfig | None = None
    via: ObjectSpec | None = None


def _state(task: TaskSpec, symbol: str, where: str) -> tuple[Place | None, JointState | None]:
    for p in task.places:
        if p.name == symbol:
            return p, None
    for o in task.objects:
        for js in o.states:
            if f"{o.name}_{js.name}" == symbol:
                return None, js
    raise PlanningError(f"{where}: unknown state {symbol!r} in task {task.name!r}")


def _base(task: TaskSpec, symbol: str, where: str) -> BasePose:
    if symbol == "base_start":
        return task.robot.base
    if not symbol.startswith("base_"):
        raise PlanningError(f"{where}: {symbol!r} is not a base state")
    place, js = _state(task, symbol[len("base_"):], where)
    pose = place.base if place is not None else js.base
    if pose is None:
        raise PlanningError(f"{where}: state {symbol[5:]!r} has no pre-sampled base pose")
    return pose


def parse_plan(plan: list[str], task: TaskSpec) -> list[SymbolicAction]:
    """Resolve every action of ``plan`` (VKC or conventional) against ``task``.

    Raises:
        PlanningError: an action, object or state the task does not have, or wrong arity; the message
            gives the action's index and text.
    """
    objects = {o.name: o for o in task.objects}
    held_tool: ObjectSpec | None = None
    out = []
    for i, text in enumerate(plan):
        where = f"plan action {i} {text!r}"
        try:
            call = ActionCall.parse(text)
        except ValueError:
            call = None
        if call is None or call.name not in VERBS:
            raise PlanningError(f"{where}: unknown action; expected one of {', '.join(VERBS)}")
        name, args = call.name, list(call.args)
        verb = VERBS[name]
        arity = ARITY[name]
        if len(args) != arity:
            raise PlanningError(f"{where}: {name} takes {arity} arguments, got {len(args)}")
        if verb in ("goto", "move"):
            if verb == "move":
                out.append(SymbolicAction(i, text, name, verb, base=_base(task, args[1], where)))
            else:
                cfg = task.robot.configs.get(args[2])
                if cfg is None and args[2] != "start":
                    raise PlanningError(f"{where}: unknown robot configuration {args[2]!r}")
                out.append(SymbolicAction(i, text, name, verb, config=cfg))
            continue
        obj = objects.get(args[0])
        if obj is None:
            raise PlanningError(f"{where}: unknown object {args[0]!r} in task {task.name!r}")
        if verb in ("open", "close"):
            _, frm = _state(task, args[1], where)
            _, to = _state(task, args[2], where)
            out.append(SymbolicAction(i, text, name, verb, obj, args[2], joint_state=to, from_state=frm,
                                      base=_base(task, args[3], where)))
            continue
        place, js = _state(task, args[1], where)
        base = _base(task, args[2], where) if name in ("pick", "place") else None
        via = held_tool if obj.kind != "tool" else None
        out.append(SymbolicAction(i, text, name, verb, obj, args[1], place=place, joint_state=js, base=base,
                                  via=via))
        if obj.kind == "tool":
            held_tool = obj if verb == "pick" else None
    return out
