"""Grounding unified-planning problems for the width-search planners.

Two grounders produce the same :class:`~vkc_up.planners.strips.GroundTask`:

- ``"lifted"`` (the default): our own relaxed-reachability grounder. It reads the UP problem's lifted
  actions once, separates *static* predicates (no action changes them; their true atoms are the initial
  ones) from fluent ones, and computes the fixpoint of relaxed reachability: a ground action is reachable
  when its positive preconditions are reachable atoms (static ones: initial atoms), its static negative
  preconditions and (in)equalities hold, and its parameters' types match; its add effects (conditional
  ones when their positive condition atoms are reachable) become reachable atoms. Bindings come from
  joins over indexed atoms, so only groundings consistent with the static facts are ever enumerated.
  This is the relaxed exploration Fast Downward's translator does (``instantiate.explore``); actions
  whose every effect is statically impossible are dropped, as Fast Downward does.
- ``"fd"``: Fast Downward's own translator (shipped with up-fast-downward) on the PDDL that UP's
  ``PDDLWriter`` writes. Slower (it writes and parses PDDL); kept as the reference the tests compare the
  lifted grounder against, and selectable with ``grounder=fd``.

Both first bring the problem into the fragment they read — conjunctions of (negated) Boolean fluents,
(in)equalities and constants in preconditions and goals; Boolean assignments of constants, optionally
conditional, as effects. Disjunctions, implications, quantifiers and ``forall`` effects are compiled
away with UP's own compilers (``up_quantifiers_remover``, ``up_disjunctive_conditions_remover``);
negative preconditions and conditional effects are kept and compiled for LAPKT by
:func:`~vkc_up.planners.strips.compile_strips`. Anything else (numeric or object-valued fluents,
durative actions, ...) raises :class:`~vkc_up.errors.PlanningError` naming the feature.
"""

from __future__ import annotations

import io
import itertools
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any, Callable

from vkc_up.errors import PlanningError
from vkc_up.planners.strips import CondEffect, GroundAction, GroundTask

GROUNDERS = ("lifted", "fd")



class _NeedsCompilation(Exception):
    """Internal: the expression uses a feature UP's compilers must remove first."""

    def __init__(self, feature: str, kind: str) -> None:
        super().__init__(feature)
        self.feature = feature
        self.kind = kind  # "quantifiers" | "disjunctions"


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

    def to_original(self, action_instance):
        """Map an action instance of :attr:`problem` back to the problem the user gave."""
        for fn in reversed(self.map_back):
            action_instance = fn(action_instance)
        return action_instance


# ------------------------------------------------------------------------------------------------
# Reading a UP problem
# ------------------------------------------------------------------------------------------------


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
        if not fluent.type.is_bool_type():
            raise PlanningError(
                f"fluent {fluent.name!r} has type {fluent.type}; the width-search planners "
                "support Boolean fluents only (no numeric or object-valued fluents)"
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


def read_problem(problem) -> LiftedTask:
    """Read a UP problem, compiling quantifiers and disjunctions away with UP's compilers if needed.

    Raises:
        PlanningError: the problem uses a feature that cannot be compiled away (named in the message).
    """
    _check_problem(problem)
    map_back: list[Callable] = []
    for _ in range(3):
        try:
            lifted = _read(problem)
            lifted.map_back = map_back
            return lifted
        except _NeedsCompilation as need:
            problem, fn = _compile(problem, need)
            map_back.append(fn)
    raise PlanningError("could not compile the problem into conjunctive STRIPS")  # pragma: no cover


def _compile(problem, need: _NeedsCompilation):
    from unified_planning.engines import CompilationKind
    from unified_planning.shortcuts import Compiler

    kinds = {
        "quantifiers": (CompilationKind.QUANTIFIERS_REMOVING, "up_quantifiers_remover"),
        "disjunctions": (CompilationKind.DISJUNCTIVE_CONDITIONS_REMOVING, "up_disjunctive_conditions_remover"),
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


# ------------------------------------------------------------------------------------------------
# The lifted relaxed-reachability grounder
# ------------------------------------------------------------------------------------------------


class _Facts:
    """Atoms per predicate (insertion-ordered, so grounding is deterministic) with lazily built
    indexes on bound argument positions."""

    def __init__(self) -> None:
        self.sets: dict[str, dict[tuple, None]] = defaultdict(dict)
        self.indexes: dict[str, dict[tuple[int, ...], dict[tuple, list[tuple]]]] = defaultdict(dict)

    def add(self, pred: str, args: tuple) -> bool:
        s = self.sets[pred]
        if args in s:
            return False
        s[args] = None
        indexes = self.indexes.get(pred)
        if indexes:
            get = args.__getitem__
            for positions, index in indexes.items():
                index.setdefault(tuple(map(get, positions)), []).append(args)
        return True

    def lookup(self, pred: str, positions: tuple[int, ...], key: tuple):
        if not positions:
            return self.sets.get(pred, ())
        by_pos = self.indexes[pred]
        index = by_pos.get(positions)
        if index is None:
            index = {}
            for args in self.sets.get(pred, ()):
                index.setdefault(tuple(args[i] for i in positions), []).append(args)
            by_pos[positions] = index
        return index.get(key, ())


_GENERATED: dict[tuple[str, str], Callable] = {}


def _generated(src: str, name: str = "") -> Callable:
    """The function that the generated Python ``src`` defines (``def name``) or is (a ``lambda``).

    The source depends only on a domain's lifted actions and the join order chosen for them, so it
    repeats from problem to problem of one domain: compiled functions are kept by their source (pure
    functions of their arguments), which saves compiling them again on every solve (about 1 ms of a
    16-object solve).
    """
    key = (src, name)
    fn = _GENERATED.get(key)
    if fn is None:
        if len(_GENERATED) >= 4096:
            _GENERATED.clear()
        if name:
            namespace: dict = {}
            exec(src, namespace)  # noqa: S102 - generated from parameter indices and repr() only
            fn = namespace[name]
        else:
            fn = eval(src)  # noqa: S307 - generated from parameter indices and repr() only
        _GENERATED[key] = fn
    return fn


def _plan_joins(schema: Schema, static: set[str], sizes: dict[str, int], static_negations: bool = True):
    """Order the positive preconditions for the join; schedule checks as soon as their vars are bound.

    Returns a list of steps; each step is (kind, data, checks) where kind is "atom" (join an atom) or
    "free" (enumerate a parameter's type); checks are the negative static atoms / equalities to test.
    """
    n = len(schema.params)
    bound: set[int] = set()
    remaining = list(schema.pos)
    steps = []
    while remaining:
        def score(atom: LAtom):
            vars_ = {a for a in atom.args if isinstance(a, int)}
            new = len(vars_ - bound)
            return (atom.pred not in static, new > 0 and len(vars_ & bound) == 0, new,
                    sizes.get(atom.pred, 0))
        atom = min(remaining, key=score)
        remaining.remove(atom)
        steps.append(["atom", atom, []])
        bound |= {a for a in atom.args if isinstance(a, int)}
    for i in range(n):
        if i not in bound:
            steps.append(["free", i, []])
            bound.add(i)
    # schedule checks
    checks = [("neg", atom) for atom in schema.neg if atom.pred in static] if static_negations else []
    checks += [("eq", eq) for eq in schema.eqs]
    seen: set[int] = set()
    pending = list(checks)
    for step in steps:
        if step[0] == "atom":
            seen |= {a for a in step[1].args if isinstance(a, int)}
        else:
            seen.add(step[1])
        keep = []
        for chk in pending:
            args = chk[1].args if chk[0] == "neg" else (chk[1][0], chk[1][1])
            if all(not isinstance(a, int) or a in seen for a in args):
                step[2].append(chk)
            else:
                keep.append(chk)
        pending = keep
    return steps, pending  # pending non-empty only for 0-parameter schemas


def _value(arg, binding):
    return binding[arg] if isinstance(arg, int) else arg


def _compile_enumerator(schema: Schema, steps):
    """Compile a schema's join plan into a Python function of nested loops.

    The function ``enum(facts, doms, init_static, ordered)`` returns the list of parameter tuples
    (bindings) that satisfy the positive preconditions against ``facts``, the parameters' types
    (``doms``: one set of object names per parameter; ``ordered``: the same as tuples, in the order the
    problem declares its objects, which parameters bound by no precondition are enumerated in, so
    that the order of the ground actions does not depend on string hashing) and the scheduled static
    negative / equality checks. Generating
    the loops once per schema is several times faster than interpreting the plan per binding.
    """
    n = len(schema.params)
    lines = ["def enum(facts, doms, init_static, ordered):", " lookup = facts.lookup", " sets = facts.sets",
             " out = []"]
    bound: set[int] = set()
    depth = 1

    def val(a) -> str:
        return f"v{a}" if isinstance(a, int) else repr(a)

    def emit(text: str) -> None:
        lines.append(" " * depth + text)

    def emit_checks(chks) -> None:
        for kind, item in chks:
            if kind == "neg":
                args = "".join(val(a) + ", " for a in item.args)
                emit(f"if ({args}) in init_static[{item.pred!r}]: continue")
            else:
                a, b, positive = item
                emit(f"if {val(a)} {'!=' if positive else '=='} {val(b)}: continue")

    for k, (kind, data, chks) in enumerate(steps):
        if kind == "free":
            emit(f"for v{data} in ordered[{data}]:")  # the declared order, not a set's hash order
            depth += 1
            bound.add(data)
        else:
            atom: LAtom = data
            positions, key, fresh, repeat = [], [], [], []
            seen_here: set[int] = set()
            for pos, a in enumerate(atom.args):
                if isinstance(a, int) and a not in bound:
                    if a in seen_here:
                        repeat.append((pos, a))
                    else:
                        fresh.append((pos, a))
                        seen_here.add(a)
                else:
                    positions.append(pos)
                    key.append(val(a))
            if positions:
                key_src = "(" + "".join(x + ", " for x in key) + ")"
                emit(f"for t{k} in lookup({atom.pred!r}, {tuple(positions)!r}, {key_src}):")
            else:
                emit(f"for t{k} in sets.get({atom.pred!r}, ()):")
            depth += 1
            for pos, a in fresh:
                emit(f"v{a} = t{k}[{pos}]")
                emit(f"if v{a} not in doms[{a}]: continue")
                bound.add(a)
            for pos, a in repeat:
                emit(f"if t{k}[{pos}] != v{a}: continue")
        emit_checks(chks)
    emit("out.append((" + "".join(f"v{i}, " for i in range(n)) + "))")
    lines.append(" return out")
    return _generated("\n".join(lines), "enum")


def _ground_atom(atom: LAtom, binding) -> tuple:
    return tuple(_value(a, binding) for a in atom.args)


def _args_src(atom: LAtom) -> str:
    parts = [f"b[{a}]" if isinstance(a, int) else repr(a) for a in atom.args]
    return "(" + "".join(p + ", " for p in parts) + ")"


def _keys_fn(atoms: list[LAtom]):
    """A compiled ``binding -> ((pred, args), ...)`` for the atoms (grounding's inner loop)."""
    body = ", ".join(f"({a.pred!r}, {_args_src(a)})" for a in atoms)
    return _generated(f"lambda b: ({body}{',' if atoms else ''})")


def ground_lifted(lifted: LiftedTask, fd_compatible: bool = False, sink=None) -> GroundTask:
    """Ground a :class:`LiftedTask` by relaxed reachability (see the module docstring).

    Args:
        lifted: the task.
        fd_compatible: reproduce Fast Downward's exploration exactly. Fast Downward's relaxation drops
            *every* negative literal while exploring, even on static predicates, and only afterwards
            removes the actions whose static negative preconditions fail; so an atom added only by such
            an impossible action (``carry(drawer0)`` via ``pick`` with ``not ArtiObj(drawer0)``) still
            counts as reachable and makes more actions (``place drawer0 ...``) "reachable". By default
            (False) static negative literals are checked during exploration, which gives a subset of
            Fast Downward's actions without losing any action that can ever be applied.
        sink: a :class:`~vkc_up.planners.strips.StripsStream` that receives the ground actions as they
            are built (only when no action has conditional effects and the goal is relaxed-reachable;
            ``sink.started`` tells), so that the LAPKT worker loads them while grounding goes on.
    """
    static = {pred for pred in {a.pred for s in lifted.schemas for a in s.pos + s.neg}
              | set(lifted.init) if pred not in lifted.fluent_preds}
    init_static = {p: lifted.init.get(p, {}) for p in static}
    facts = _Facts()
    for pred, tuples in lifted.init.items():
        for args in tuples:
            facts.add(pred, args)
    sizes = {p: len(s) for p, s in facts.sets.items()}
    plans = []
    enumerators = []
    for schema in lifted.schemas:
        steps, leftover = _plan_joins(schema, static, sizes, not fd_compatible)
        plans.append((steps, leftover, [set(d) for d in schema.domains]))
        enumerators.append(_compile_enumerator(schema, steps))
    reached: dict[tuple[int, tuple], list[int] | None] = {}  # (schema, binding) -> cond. adds not yet fired
    order: list[tuple[int, tuple]] = []
    pending_keys: list[tuple[int, tuple]] = []
    fire_plans = []
    for schema in lifted.schemas:
        plain = [e.atom for e in schema.effects if e.add and not (e.pos or e.neg or e.eqs)]
        cond = [i for i, e in enumerate(schema.effects) if e.add and (e.pos or e.neg or e.eqs)]
        fire_plans.append((_keys_fn(plain), cond))

    def effect_ready(eff: LEffect, binding) -> bool:
        for a, b, positive in eff.eqs:
            if (_value(a, binding) == _value(b, binding)) != positive:
                return False
        for atom in eff.pos:
            if _ground_atom(atom, binding) not in facts.sets.get(atom.pred, ()):
                return False
        if not fd_compatible:
            for atom in eff.neg:
                if atom.pred in static and _ground_atom(atom, binding) in init_static[atom.pred]:
                    return False
        return True

    changed = True
    dirty: set[str] | None = None  # predicates that got new atoms in the last round (None: first)
    while changed:
        changed = False
        new_preds: set[str] = set()
        for si, schema in enumerate(lifted.schemas):
            if schema.false_pre:
                continue
            if dirty is not None and not any(a.pred in dirty for a in schema.pos):
                continue  # the same joins would give the same bindings
            steps, leftover, domain_sets = plans[si]
            if leftover and not all(
                (c[0] == "eq" and ((c[1][0] == c[1][1]) == c[1][2]))
                or (c[0] == "neg" and _ground_atom(c[1], ()) not in init_static[c[1].pred])
                for c in leftover
            ):
                continue
            new_bindings = []
            for binding in enumerators[si](facts, domain_sets, init_static, schema.domains):
                if (si, binding) not in reached:
                    new_bindings.append(binding)
            plain_add_fn, conditional_adds = fire_plans[si]
            for binding in new_bindings:
                order.append((si, binding))
                for pred, args in plain_add_fn(binding):  # unconditional adds fire at once
                    if facts.add(pred, args):
                        changed = True
                        new_preds.add(pred)
                if conditional_adds:
                    reached[(si, binding)] = list(conditional_adds)
                    pending_keys.append((si, binding))
                else:
                    reached[(si, binding)] = None
        # conditional add effects (also pending ones of earlier actions) fire once their condition is
        # relaxed-reachable
        for key in pending_keys:
            pending = reached[key]
            if not pending:
                continue
            si, binding = key
            schema = lifted.schemas[si]
            still = []
            for ei in pending:
                eff = schema.effects[ei]
                if effect_ready(eff, binding):
                    if facts.add(eff.atom.pred, _ground_atom(eff.atom, binding)):
                        changed = True
                        new_preds.add(eff.atom.pred)
                else:
                    still.append(ei)
            reached[key] = still
        dirty = new_preds
    if fd_compatible:  # now drop the actions whose static negative preconditions fail
        order = [(si, b) for si, b in order
                 if not any(a.pred in static and _ground_atom(a, b) in init_static[a.pred]
                            for a in lifted.schemas[si].neg)]
    return _build_ground_task(lifted, static, init_static, facts, order, sink)


def _compile_schema(schema: Schema, static: set[str]):
    """Compile one schema's ground-action builder for :func:`_build_ground_task`.

    Returns ``(build, conditional)``: ``build(b, I, G)`` maps a binding to the tuples
    ``(pre, neg, add, delete)`` of atom indices (``I`` is the atom index, ``G`` its ``get``; negative
    preconditions and deletes of atoms that are never true are dropped), and ``conditional`` lists the
    conditional effects with a key function for their target atom.
    """
    pos_dyn = [a for a in schema.pos if a.pred not in static]
    neg_dyn = [a for a in schema.neg if a.pred not in static]
    plain_add = [e.atom for e in schema.effects if e.add and not (e.pos or e.neg or e.eqs)]
    plain_del = [e.atom for e in schema.effects if not e.add and not (e.pos or e.neg or e.eqs)]
    conditional = [e for e in schema.effects if e.pos or e.neg or e.eqs]

    def key(a: LAtom) -> str:
        return f"({a.pred!r}, {_args_src(a)})"

    def dedupe(atoms: list[LAtom], src: str) -> str:
        # two atoms of one predicate may coincide when parameters are bound to the same object
        preds = [a.pred for a in atoms]
        return f"tuple(dict.fromkeys({src}))" if len(set(preds)) != len(preds) else src

    def maybe(atoms):
        if not atoms:
            return "()"
        src = "tuple(x for x in (" + "".join(f"G({key(a)}), " for a in atoms) + ") if x is not None)"
        return dedupe(atoms, src)

    # build(): each atom's key is made (and hashed) once, shared by preconditions and effects
    lines = ["def build(b, I, G):"]
    names: dict[str, str] = {}

    def var(a: LAtom) -> str:
        k = key(a)
        if k not in names:
            names[k] = f"k{len(names)}"
            lines.append(f" {names[k]} = {k}")
        return names[k]

    def must_src(atoms):
        return dedupe(atoms, "(" + "".join(f"I[{var(a)}], " for a in atoms) + ")")

    def maybe_src(atoms, tag):
        if not atoms:
            return "()"
        if len(atoms) == 1:
            lines.append(f" {tag} = G({var(atoms[0])})")
            return f"(({tag},) if {tag} is not None else ())"
        keys = "".join(f"G({var(a)}), " for a in atoms)
        return dedupe(atoms, f"tuple([x for x in ({keys}) if x is not None])")

    parts = [must_src(pos_dyn), maybe_src(neg_dyn, "n0"), must_src(plain_add), maybe_src(plain_del, "d0")]
    lines.append(f" return ({', '.join(parts)})")
    build = _generated("\n".join(lines), "build")
    negs = None
    if neg_dyn or not pos_dyn:
        # for the streaming pre-pass: the negative preconditions, and whether the action is kept
        kept = "True" if plain_add else f"bool({maybe(plain_del)})"
        negs = _generated(f"lambda b, G: ({maybe(neg_dyn)}, {kept})")
    return build, [(e, _keys_fn([e.atom])) for e in conditional], negs


def _build_ground_task(lifted, static, init_static, facts: _Facts, order, sink=None) -> GroundTask:
    atom_index: dict[tuple[str, tuple], int] = {}
    atoms: list[str] = []
    for pred in sorted(lifted.fluent_preds):
        for args in sorted(facts.sets.get(pred, ())):
            atom_index[(pred, args)] = len(atoms)
            atoms.append(f"({' '.join((pred, *args))})")
    init = {atom_index[(p, a)] for p in lifted.fluent_preds for a in lifted.init.get(p, ())}

    def static_true(pred, args) -> bool:
        return args in init_static.get(pred, ())

    goal_pos, goal_neg, reachable = _ground_goal(lifted, static, static_true, atom_index)
    compiled = [_compile_schema(sc, static) for sc in lifted.schemas]
    get = atom_index.get
    stream = sink is not None and reachable and not any(c for _, c, _ in compiled)
    if stream:
        # The atoms used negatively (their complements are STRIPS atoms) must be known before the
        # first action is handed over: the same set compile_strips collects from the finished task.
        # So must whether some action has no precondition at all (it gets an always-true atom).
        negated = set(goal_neg)
        needs_true = False
        no_pos = [not any(a.pred not in static for a in sc.pos) for sc in lifted.schemas]
        for si, binding in order:
            negs = compiled[si][2]
            if negs is not None:
                neg, kept = negs(binding, get)
                if kept:
                    if neg:
                        negated.update(neg)
                    elif no_pos[si]:
                        needs_true = True
        sink.begin(atoms, init, goal_pos, goal_neg, negated, needs_true, len(order))
        negated_preds = {key[0] for key, idx in atom_index.items() if idx in negated}
        shapes = [_schema_shape(sc, static, negated_preds) for sc in lifted.schemas]
        sink_add = sink.add_parts
    actions: list[GroundAction] = []
    names = [sc.name for sc in lifted.schemas]
    for si, binding in order:
        build, conditional, _ = compiled[si]
        pre, neg, add, delete = build(binding, atom_index, get)
        if not conditional:
            if add or delete:
                if stream:
                    sink_add(len(actions), pre, neg, add, delete, shapes[si])
                actions.append(GroundAction(si, binding, names[si], pre, neg, add, delete, ()))
            continue  # no effect: dropped, as Fast Downward does
        add, delete = list(add), list(delete)
        cond = []
        for eff, target_fn in conditional:
            if any((_value(a, binding) == _value(b, binding)) != positive for a, b, positive in eff.eqs):
                continue
            cpos, cneg, possible = [], [], True
            for atom in eff.pos:
                args = _ground_atom(atom, binding)
                if atom.pred in static:
                    possible = possible and static_true(atom.pred, args)
                else:
                    idx = get((atom.pred, args))
                    if idx is None:
                        possible = False
                    else:
                        cpos.append(idx)
            for atom in eff.neg:
                args = _ground_atom(atom, binding)
                if atom.pred in static:
                    possible = possible and not static_true(atom.pred, args)
                else:
                    idx = get((atom.pred, args))
                    if idx is not None:
                        cneg.append(idx)
            if not possible:
                continue
            target = get(target_fn(binding)[0])
            if target is None:
                continue  # deleting an atom that is never true
            if cpos or cneg:
                cond.append(CondEffect(tuple(cpos), tuple(cneg),
                                       (target,) if eff.add else (), () if eff.add else (target,)))
            elif eff.add:
                add.append(target)
            else:
                delete.append(target)
        if not (add or delete or cond):
            continue  # no effect: dropped, as Fast Downward does
        actions.append(GroundAction(si, binding, names[si], pre, neg, tuple(dict.fromkeys(add)),
                                    tuple(dict.fromkeys(delete)), tuple(cond)))
    return GroundTask(atoms, init, tuple(goal_pos), tuple(goal_neg), actions, reachable,
                      {"grounder": "lifted", "ground_actions": len(actions), "atoms": len(atoms)})


def _schema_shape(schema: Schema, static: set[str], negated_preds: set[str]) -> tuple[bool, bool, bool, bool]:
    """What :meth:`~vkc_up.planners.strips.StripsStream.add` must check for this schema's actions:
    ``(an atom may be both added and deleted, negative preconditions, an added atom may have a
    complement, a deleted atom may have one)`` (conservative: by predicate)."""
    adds = {e.atom.pred for e in schema.effects if e.add}
    dels = {e.atom.pred for e in schema.effects if not e.add}
    negs = any(a.pred not in static for a in schema.neg)
    return bool(adds & dels), negs, bool(adds & negated_preds), bool(dels & negated_preds)


def _ground_goal(lifted, static, static_true, atom_index):
    """The goal as atom indices ``(pos, neg, reachable)``; static and never-true atoms evaluated away."""
    goal_pos, goal_neg, reachable = [], [], not lifted.goal_false
    for a, b, positive in lifted.goal_eqs:
        if (a == b) != positive:
            reachable = False
    for atom in lifted.goal_pos:
        args = _ground_atom(atom, ())
        if atom.pred in static:
            reachable = reachable and static_true(atom.pred, args)
            continue
        idx = atom_index.get((atom.pred, args))
        if idx is None:
            reachable = False
        else:
            goal_pos.append(idx)
    for atom in lifted.goal_neg:
        args = _ground_atom(atom, ())
        if atom.pred in static:
            reachable = reachable and not static_true(atom.pred, args)
            continue
        idx = atom_index.get((atom.pred, args))
        if idx is not None:
            goal_neg.append(idx)
    return goal_pos, goal_neg, reachable


# ------------------------------------------------------------------------------------------------
# Fast Downward's translator as the reference grounder
# ------------------------------------------------------------------------------------------------


def fd_reachable_actions(problem) -> tuple[Any, list, Any]:
    """Run Fast Downward's translator (normalize + relaxed exploration) on a UP problem.

    Returns ``(writer, propositional_actions, explore_result)``; the actions' names are in the
    PDDL writer's namespace (``writer.get_item_named`` maps them back).
    """
    import unified_planning as up
    from fast_downward.translate.instantiate import explore
    from fast_downward.translate.normalize import normalize
    from fast_downward.translate.options import set_options
    from fast_downward.translate.pddl_parser import lisp_parser, parsing_functions

    writer = up.io.PDDLWriter(problem)
    domain = writer.get_domain().split("\n")
    prob = writer.get_problem().split("\n")
    saved = sys.stdout
    sys.stdout = io.StringIO()
    try:
        set_options(["domain.pddl", "problem.pddl"])
        task = parsing_functions.parse_task(lisp_parser.parse_nested_list(domain),
                                            lisp_parser.parse_nested_list(prob))
        normalize(task)
        result = explore(task)
    finally:
        sys.stdout = saved
    return writer, result[2], result


def ground_fd(lifted: LiftedTask) -> GroundTask:
    """Ground with Fast Downward's translator; the result is expressed in our own names."""
    writer, fd_actions, result = fd_reachable_actions(lifted.problem)
    schema_by_name = {s.name: i for i, s in enumerate(lifted.schemas)}

    def item(name):
        return writer.get_item_named(name).name

    atom_index: dict[tuple[str, tuple], int] = {}
    atoms: list[str] = []

    def idx(fd_atom) -> int:
        key = (item(fd_atom.predicate), tuple(item(a) for a in fd_atom.args))
        if key not in atom_index:
            atom_index[key] = len(atoms)
            atoms.append(f"({key[0]}{''.join(' ' + a for a in key[1])})")
        return atom_index[key]

    for fact in sorted(result[1], key=str):
        idx(fact)
    actions = []
    for act in fd_actions:
        parts = act.name.strip("()").split()
        schema = schema_by_name[item(parts[0])]
        args = tuple(item(a) for a in parts[1:])
        pre = tuple(idx(lit) for lit in act.precondition if not lit.negated)
        neg = tuple(idx(lit) for lit in act.precondition if lit.negated)
        add, delete, cond = [], [], []
        for conds, atom in act.add_effects:
            if conds:
                cond.append(CondEffect(tuple(idx(c) for c in conds if not c.negated),
                                       tuple(idx(c) for c in conds if c.negated), (idx(atom),), ()))
            else:
                add.append(idx(atom))
        for conds, atom in act.del_effects:
            if conds:
                cond.append(CondEffect(tuple(idx(c) for c in conds if not c.negated),
                                       tuple(idx(c) for c in conds if c.negated), (), (idx(atom),)))
            else:
                delete.append(idx(atom))
        actions.append(GroundAction(schema, args, lifted.schemas[schema].name, pre, neg, tuple(add),
                                    tuple(delete), tuple(cond)))
    init = {atom_index[(p, a)] for p in lifted.fluent_preds for a in lifted.init.get(p, ())
            if (p, a) in atom_index}
    goal = result[3]
    reachable = result[0] and goal is not None
    goal_pos = tuple(idx(g) for g in (goal or []) if not g.negated)
    goal_neg = tuple(idx(g) for g in (goal or []) if g.negated)
    return GroundTask(atoms, init, goal_pos, goal_neg, actions, reachable,
                      {"grounder": "fd", "ground_actions": len(actions), "atoms": len(atoms)})


def ground(problem_or_lifted, grounder: str = "lifted", sink=None) -> tuple[LiftedTask, GroundTask]:
    """Read (if needed) and ground a UP problem with the named grounder (``lifted`` or ``fd``).

    ``sink`` (a :class:`~vkc_up.planners.strips.StripsStream`) receives the ground actions while the
    lifted grounder builds them, when it can (see :func:`ground_lifted`); the ``fd`` grounder never
    streams.
    """
    if grounder not in GROUNDERS:
        raise PlanningError(f"unknown grounder {grounder!r}; expected one of {', '.join(GROUNDERS)}")
    lifted = problem_or_lifted if isinstance(problem_or_lifted, LiftedTask) else read_problem(problem_or_lifted)
    task = ground_lifted(lifted, sink=sink) if grounder == "lifted" else ground_fd(lifted)
    return lifted, task
