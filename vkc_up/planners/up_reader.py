"""Reading a unified-planning problem into the grounder's lifted form (:class:`LiftedTask`).

The grounders read one fragment: conjunctions of (negated) Boolean fluents, (in)equalities of objects
and constants in preconditions and goals; Boolean assignments of constants, optionally conditional, as
effects. Object-valued fluents, disjunctions, implications, quantifiers and ``forall`` effects are
compiled away first with UP's own compilers (``up_usertype_fluents_remover``,
``up_quantifiers_remover``, ``up_disjunctive_conditions_remover``); negative preconditions and
conditional effects are kept and compiled for LAPKT by :func:`~vkc_up.planners.strips.compile_strips`.
Anything else (numeric fluents, durative actions, ...) raises :class:`~vkc_up.errors.PlanningError`
naming the feature.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any, Callable

from vkc_up.errors import PlanningError

class _NeedsCompilation(Exception):
    """Internal: the expression uses a feature UP's compilers must remove first."""

    def __init__(self, feature: str, kind: str) -> None:
        super().__init__(feature)
        self.feature = feature
        self.kind = kind  # "quantifiers" | "disjunctions" | "object_fluents"


@dataclass(frozen=True)
class LAtom:
    """A lifted atom; each argument is a parameter index (int) or an object name (str)."""

    pred: str
    args: tuple


@dataclass
class LEffect:
    pos: list[LAtom]
    neg: list[LAtom]
    eqs: list[tuple[Any, Any, bool]]
    atom: LAtom
    add: bool


@dataclass
class Schema:
    """A lifted action in the grounder's form."""

    name: str
    up_action: Any
    params: list[str]
    domains: list[tuple[str, ...]]  # objects of each parameter's type
    pos: list[LAtom]
    neg: list[LAtom]
    eqs: list[tuple[Any, Any, bool]]
    effects: list[LEffect]
    false_pre: bool = False


@dataclass
class LiftedTask:
    """A UP problem read into plain Python structures (after UP compilations, if any)."""

    problem: Any  # the (possibly compiled) UP problem the schemas belong to
    schemas: list[Schema]
    objects: dict[str, Any]  # name -> UP Object
    init: dict[str, dict[tuple[str, ...], None]]  # predicate -> true tuples (an ordered set)
    goal_pos: list[LAtom]
    goal_neg: list[LAtom]
    goal_eqs: list[tuple[Any, Any, bool]]
    goal_false: bool
    fluent_preds: set[str]
    map_back: list[Callable] = field(default_factory=list)  # compiler map_back_action_instance, in order

    def to_original(self, up_plan):
        """Map a ``SequentialPlan`` of :attr:`problem` back to the problem the user gave.

        An instance of an action a compiler added (the disjunctive-goal remover's goal actions) maps
        to None and leaves the plan, as UP's own compiling planners do.
        """
        for fn in reversed(self.map_back):
            up_plan = up_plan.replace_action_instances(fn)
        return up_plan


def _arg(node, param_index: dict[str, int], where: str):
    if node.is_parameter_exp():
        name = node.parameter().name
        if name not in param_index:  # pragma: no cover - UP guarantees this
            raise PlanningError(f"{where}: unknown parameter {name!r}")
        return param_index[name]
    if node.is_object_exp():
        return node.object().name
    if node.is_variable_exp():
        raise _NeedsCompilation("quantified variable", "quantifiers")
    raise PlanningError(
        f"{where}: unsupported argument {node} (only parameters and objects can be fluent arguments)"
    )


def _atom(node, param_index, where) -> LAtom:
    fluent = node.fluent()
    if not fluent.type.is_bool_type():
        raise PlanningError(
            f"{where}: fluent {fluent.name!r} has type {fluent.type}; the width-search planners "
            "support Boolean fluents only (no numeric or object-valued fluents)"
        )
    return LAtom(fluent.name, tuple(_arg(a, param_index, where) for a in node.args))


def _literals(node, param_index, where, positive=True, out=None):
    """Flatten a condition into literals: ("atom", sign, LAtom) | ("eq", sign, a, b) | ("const", v)."""
    if out is None:
        out = []
    if node.is_bool_constant():
        out.append(("const", node.bool_constant_value() == positive))
    elif node.is_fluent_exp():
        out.append(("atom", positive, _atom(node, param_index, where)))
    elif node.is_not():
        _literals(node.arg(0), param_index, where, not positive, out)
    elif node.is_and() and positive:
        for a in node.args:
            _literals(a, param_index, where, True, out)
    elif node.is_or() and not positive:
        for a in node.args:
            _literals(a, param_index, where, False, out)
    elif node.is_equals():
        a, b = node.arg(0), node.arg(1)
        if not a.type.is_user_type():
            raise PlanningError(f"{where}: equality on {a.type} is not supported (objects only)")
        out.append(("eq", positive, _arg(a, param_index, where), _arg(b, param_index, where)))
    elif node.is_exists() or node.is_forall():
        raise _NeedsCompilation("quantified condition", "quantifiers")
    elif node.is_or() or node.is_and() or node.is_implies() or node.is_iff():
        raise _NeedsCompilation("disjunctive condition", "disjunctions")
    else:
        raise PlanningError(
            f"{where}: unsupported condition {node} ({node.node_type.name}); the width-search "
            "planners read Boolean fluents, equality, and/or/not/imply, exists/forall"
        )
    return out


def _split(lits):
    pos, neg, eqs, false = [], [], [], False
    for lit in lits:
        if lit[0] == "const":
            false = false or not lit[1]
        elif lit[0] == "atom":
            (pos if lit[1] else neg).append(lit[2])
        else:
            eqs.append((lit[2], lit[3], lit[1]))
    return pos, neg, eqs, false


def _check_problem(problem) -> None:
    import unified_planning.model as upm

    if not isinstance(problem, upm.Problem):
        raise PlanningError(
            f"the width-search planners solve classical unified_planning Problem objects, "
            f"got {type(problem).__name__}"
        )
    for action in problem.actions:
        if not isinstance(action, upm.InstantaneousAction):
            raise PlanningError(
                f"action {action.name!r} is a {type(action).__name__}; the width-search planners "
                "support instantaneous actions only"
            )
    if getattr(problem, "trajectory_constraints", None):
        raise PlanningError("trajectory constraints are not supported by the width-search planners")
    if getattr(problem, "state_invariants", None):
        raise PlanningError("state invariants are not supported by the width-search planners")
    for fluent in problem.fluents:
        if not (fluent.type.is_bool_type() or fluent.type.is_user_type()):
            raise PlanningError(
                f"fluent {fluent.name!r} has type {fluent.type}; the width-search planners "
                "support Boolean and object-valued fluents only (no numeric fluents)"
            )


def _objects_by_type(problem) -> tuple[dict[str, Any], dict[Any, tuple[str, ...]]]:
    objects = {}
    by_type: dict[Any, list[str]] = defaultdict(list)
    for obj in problem.all_objects:
        objects[obj.name] = obj
        t = obj.type
        while t is not None:
            by_type[t].append(obj.name)
            t = t.father
    return objects, {t: tuple(names) for t, names in by_type.items()}


def _read(problem) -> LiftedTask:
    objects, by_type = _objects_by_type(problem)
    schemas = []
    effect_preds: set[str] = set()
    for action in problem.actions:
        where = f"action {action.name!r}"
        param_index = {p.name: i for i, p in enumerate(action.parameters)}
        lits = []
        for pre in action.preconditions:
            _literals(pre, param_index, where, True, lits)
        pos, neg, eqs, false = _split(lits)
        effects = []
        for eff in action.effects:
            if eff.is_forall():
                raise _NeedsCompilation("forall effect", "quantifiers")
            if not eff.is_assignment():
                raise PlanningError(
                    f"{where}: effect {eff} is an increase/decrease; only Boolean assignments are supported"
                )
            if not eff.value.is_bool_constant():
                raise PlanningError(
                    f"{where}: effect {eff} assigns a non-constant value; only true/false are supported"
                )
            cpos, cneg, ceqs, cfalse = _split(_literals(eff.condition, param_index, where))
            if cfalse:
                continue
            atom = _atom(eff.fluent, param_index, where)
            effect_preds.add(atom.pred)
            effects.append(LEffect(cpos, cneg, ceqs, atom, eff.value.bool_constant_value()))
        domains = [by_type.get(p.type, ()) for p in action.parameters]
        schemas.append(
            Schema(action.name, action, [p.name for p in action.parameters], domains,
                   pos, neg, eqs, effects, false)
        )
    init: dict[str, dict[tuple[str, ...], None]] = defaultdict(dict)  # insertion-ordered sets
    for fluent, default in problem.fluents_defaults.items():
        if default.is_true():  # every grounding is true unless stated otherwise
            doms = [by_type.get(p.type, ()) for p in fluent.signature]
            init[fluent.name].update(dict.fromkeys(itertools.product(*doms)))
    for key, value in problem.explicit_initial_values.items():
        args = tuple(a.object().name for a in key.args)
        if value.is_true():
            init[key.fluent().name][args] = None
        else:
            init[key.fluent().name].pop(args, None)
    glits = []
    for goal in problem.goals:
        _literals(goal, {}, "goal", True, glits)
    gpos, gneg, geqs, gfalse = _split(glits)
    return LiftedTask(problem, schemas, objects, dict(init), gpos, gneg, geqs, gfalse, effect_preds)


#: How often each of UP's compilers may run on one problem. Removing quantifiers writes disjunctions
#: (an ``exists`` becomes an ``or`` over the objects), and the disjunction remover leaves quantifiers
#: inside the disjuncts it splits, so a problem with both can need the disjunction remover twice.
_MAX_RUNS = 2


def read_problem(problem) -> LiftedTask:
    """Read a UP problem, compiling object-valued fluents, quantifiers and disjunctions away with UP's
    compilers if needed.

    The compilers run in the order the reader meets the features, each again when another one's
    output needs it (at most twice).

    Raises:
        PlanningError: the problem uses a feature that cannot be compiled away (named in the message).
    """
    _check_problem(problem)
    map_back: list[Callable] = []
    if any(fluent.type.is_user_type() for fluent in problem.fluents):
        # first, as its output uses quantifiers and conditional effects that the others then remove
        problem, fn = _compile(problem, _NeedsCompilation("object-valued fluent", "object_fluents"))
        map_back.append(fn)
    runs: dict[str, int] = defaultdict(int)
    while True:
        try:
            lifted = _read(problem)
            lifted.map_back = map_back
            return lifted
        except _NeedsCompilation as need:
            if runs[need.kind] >= _MAX_RUNS:
                raise PlanningError(f"could not compile the problem into conjunctive STRIPS: a {need.feature} "
                                    f"is left after {_MAX_RUNS} runs of UP's {need.kind} remover") from None
            runs[need.kind] += 1
            problem, fn = _compile(problem, need)
            map_back.append(fn)


def _compile(problem, need: _NeedsCompilation):
    from unified_planning.engines import CompilationKind
    from unified_planning.shortcuts import Compiler

    kinds = {
        "quantifiers": (CompilationKind.QUANTIFIERS_REMOVING, "up_quantifiers_remover"),
        "disjunctions": (CompilationKind.DISJUNCTIVE_CONDITIONS_REMOVING, "up_disjunctive_conditions_remover"),
        "object_fluents": (CompilationKind.USERTYPE_FLUENTS_REMOVING, "up_usertype_fluents_remover"),
    }
    kind, name = kinds[need.kind]
    try:
        with Compiler(name=name) as compiler:
            result = compiler.compile(problem, kind)
    except Exception as exc:  # UP raises its own exception types for unsupported kinds
        raise PlanningError(
            f"the problem uses a {need.feature} that {name} cannot compile away: {exc}"
        ) from None
    return result.problem, result.map_back_action_instance
