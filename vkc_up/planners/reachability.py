"""The lifted relaxed-reachability grounder: from a :class:`~vkc_up.planners.up_reader.LiftedTask` to a
:class:`~vkc_up.planners.strips.GroundTask`.

It separates *static* predicates (no action changes them; their true atoms are the initial ones) from
fluent ones, and computes the fixpoint of relaxed reachability: a ground action is reachable when its
positive preconditions are reachable atoms (static ones: initial atoms), its static negative
preconditions and (in)equalities hold, and its parameters' types match; its add effects (conditional
ones when their positive condition atoms are reachable) become reachable atoms. Bindings come from
joins over indexed atoms (:mod:`vkc_up.planners.ground_codegen` generates the loops), so only
groundings consistent with the static facts are ever enumerated. This is the relaxed exploration Fast
Downward's translator does (``instantiate.explore``); actions whose every effect is statically
impossible are dropped, as Fast Downward does.
"""

from __future__ import annotations

from collections import defaultdict

from vkc_up.planners.ground_codegen import compile_enumerator, compile_schema, keys_fn
from vkc_up.planners.strips import CondEffect, GroundAction, GroundTask
from vkc_up.planners.up_reader import LAtom, LEffect, LiftedTask, Schema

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


def plan_joins(schema: Schema, static: set[str], sizes: dict[str, int], static_negations: bool = True):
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


def _ground_atom(atom: LAtom, binding) -> tuple:
    return tuple(_value(a, binding) for a in atom.args)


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
    exploration = _Exploration(lifted, fd_compatible)
    order = exploration.run()
    return _build_ground_task(lifted, exploration.static, exploration.init_static, exploration.facts,
                              order, sink)


class _Exploration:
    """The relaxed-reachability fixpoint of one :class:`LiftedTask`.

    :meth:`run` repeats rounds until no atom is added; each round joins every schema whose positive
    preconditions mention a predicate that got new atoms in the last round (the other joins would give
    the same bindings), fires the new bindings' plain add effects at once, and fires the conditional
    add effects whose conditions have become reachable.
    """

    def __init__(self, lifted: LiftedTask, fd_compatible: bool) -> None:
        self.lifted = lifted
        self.fd_compatible = fd_compatible
        self.static = {pred for pred in {a.pred for s in lifted.schemas for a in s.pos + s.neg}
                       | set(lifted.init) if pred not in lifted.fluent_preds}
        self.init_static = {p: lifted.init.get(p, {}) for p in self.static}
        self.facts = facts = _Facts()
        for pred, tuples in lifted.init.items():
            for args in tuples:
                facts.add(pred, args)
        sizes = {p: len(s) for p, s in facts.sets.items()}
        self.plans = []
        self.enumerators = []
        self.fire_plans = []
        for schema in lifted.schemas:
            steps, leftover = plan_joins(schema, self.static, sizes, not fd_compatible)
            self.plans.append((leftover, [set(d) for d in schema.domains]))
            self.enumerators.append(compile_enumerator(schema, steps))
            plain = [e.atom for e in schema.effects if e.add and not (e.pos or e.neg or e.eqs)]
            cond = [i for i, e in enumerate(schema.effects) if e.add and (e.pos or e.neg or e.eqs)]
            self.fire_plans.append((keys_fn(plain), cond))
        # (schema, binding) -> its conditional add effects not yet fired (None: it has none)
        self.reached: dict[tuple[int, tuple], list[int] | None] = {}
        self.order: list[tuple[int, tuple]] = []  # the reachable (schema, binding) pairs, as found
        self.pending_keys: list[tuple[int, tuple]] = []

    def run(self) -> list[tuple[int, tuple]]:
        """Explore to the fixpoint; the reachable ``(schema index, binding)`` pairs in the order found."""
        dirty: set[str] | None = None  # predicates that got new atoms in the last round (None: first)
        while dirty is None or dirty:
            new_preds: set[str] = set()
            for si, schema in enumerate(self.lifted.schemas):
                if schema.false_pre:
                    continue
                if dirty is not None and not any(a.pred in dirty for a in schema.pos):
                    continue  # the same joins would give the same bindings
                self._explore_schema(si, new_preds)
            self._fire_pending(new_preds)
            dirty = new_preds
        order = self.order
        if self.fd_compatible:  # now drop the actions whose static negative preconditions fail
            static, init_static, schemas = self.static, self.init_static, self.lifted.schemas
            order = [(si, b) for si, b in order
                     if not any(a.pred in static and _ground_atom(a, b) in init_static[a.pred]
                                for a in schemas[si].neg)]
        return order

    def _leftover_holds(self, leftover) -> bool:
        """Whether a 0-parameter schema's checks (no binding to schedule them on) hold."""
        return all((c[0] == "eq" and ((c[1][0] == c[1][1]) == c[1][2]))
                   or (c[0] == "neg" and _ground_atom(c[1], ()) not in self.init_static[c[1].pred])
                   for c in leftover)

    def _explore_schema(self, si: int, new_preds: set[str]) -> None:
        """Join schema ``si`` against the facts; record its new bindings and fire their plain adds."""
        schema = self.lifted.schemas[si]
        leftover, domain_sets = self.plans[si]
        if leftover and not self._leftover_holds(leftover):
            return
        reached, facts = self.reached, self.facts
        new_bindings = [binding for binding in
                        self.enumerators[si](facts, domain_sets, self.init_static, schema.domains)
                        if (si, binding) not in reached]
        plain_add_fn, conditional_adds = self.fire_plans[si]
        for binding in new_bindings:
            self.order.append((si, binding))
            for pred, args in plain_add_fn(binding):  # unconditional adds fire at once
                if facts.add(pred, args):
                    new_preds.add(pred)
            if conditional_adds:
                reached[(si, binding)] = list(conditional_adds)
                self.pending_keys.append((si, binding))
            else:
                reached[(si, binding)] = None

    def _fire_pending(self, new_preds: set[str]) -> None:
        """Fire the conditional add effects (also pending ones of earlier rounds) whose condition is
        relaxed-reachable now."""
        for key in self.pending_keys:
            pending = self.reached[key]
            if not pending:
                continue
            si, binding = key
            schema = self.lifted.schemas[si]
            still = []
            for ei in pending:
                eff = schema.effects[ei]
                if self._effect_ready(eff, binding):
                    if self.facts.add(eff.atom.pred, _ground_atom(eff.atom, binding)):
                        new_preds.add(eff.atom.pred)
                else:
                    still.append(ei)
            self.reached[key] = still

    def _effect_ready(self, eff: LEffect, binding) -> bool:
        for a, b, positive in eff.eqs:
            if (_value(a, binding) == _value(b, binding)) != positive:
                return False
        sets = self.facts.sets
        for atom in eff.pos:
            if _ground_atom(atom, binding) not in sets.get(atom.pred, ()):
                return False
        if not self.fd_compatible:
            for atom in eff.neg:
                if atom.pred in self.static and _ground_atom(atom, binding) in self.init_static[atom.pred]:
                    return False
        return True


def _index_atoms(lifted: LiftedTask, facts: _Facts) -> tuple[dict[tuple[str, tuple], int], list[str]]:
    """Number the reachable fluent atoms (sorted, so the numbering is deterministic)."""
    atom_index: dict[tuple[str, tuple], int] = {}
    atoms: list[str] = []
    for pred in sorted(lifted.fluent_preds):
        for args in sorted(facts.sets.get(pred, ())):
            atom_index[(pred, args)] = len(atoms)
            atoms.append(f"({' '.join((pred, *args))})")
    return atom_index, atoms


def _build_ground_task(lifted, static, init_static, facts: _Facts, order, sink=None) -> GroundTask:
    atom_index, atoms = _index_atoms(lifted, facts)
    init = {atom_index[(p, a)] for p in lifted.fluent_preds for a in lifted.init.get(p, ())}

    def static_true(pred, args) -> bool:
        return args in init_static.get(pred, ())

    goal_pos, goal_neg, reachable = _ground_goal(lifted, static, static_true, atom_index)
    compiled = [compile_schema(sc, static) for sc in lifted.schemas]
    get = atom_index.get
    stream = sink is not None and reachable and not any(c for _, c, _ in compiled)
    if stream:
        shapes = _begin_stream(sink, lifted, static, compiled, order, atoms, atom_index, init,
                               goal_pos, goal_neg)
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
        add, delete, cond = _ground_conditional(conditional, binding, static, static_true, get, add, delete)
        if not (add or delete or cond):
            continue  # no effect: dropped, as Fast Downward does
        actions.append(GroundAction(si, binding, names[si], pre, neg, add, delete, cond))
    return GroundTask(atoms, init, tuple(goal_pos), tuple(goal_neg), actions, reachable,
                      {"grounder": "lifted", "ground_actions": len(actions), "atoms": len(atoms)})


def _begin_stream(sink, lifted, static, compiled, order, atoms, atom_index, init, goal_pos, goal_neg):
    """Start the streamed hand-over; returns each schema's shape for ``sink.add_parts``.

    The atoms used negatively (their complements are STRIPS atoms) must be known before the first
    action is handed over: the same set compile_strips collects from the finished task. So must
    whether some action has no precondition at all (it gets an always-true atom).
    """
    negated = set(goal_neg)
    needs_true = False
    get = atom_index.get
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
    return [_schema_shape(sc, static, negated_preds) for sc in lifted.schemas]


def _ground_conditional(conditional, binding, static, static_true, get, add, delete):
    """Ground an action's conditional effects: ``(add, delete, cond)`` with the effects whose
    condition is statically true folded into ``add`` / ``delete`` and the impossible ones dropped."""
    add, delete = list(add), list(delete)
    cond = []
    for eff, target_fn in conditional:
        if any((_value(a, binding) == _value(b, binding)) != positive for a, b, positive in eff.eqs):
            continue
        condition = _ground_condition(eff, binding, static, static_true, get)
        if condition is None:
            continue
        target = get(target_fn(binding)[0])
        if target is None:
            continue  # deleting an atom that is never true
        cpos, cneg = condition
        if cpos or cneg:
            cond.append(CondEffect(cpos, cneg, (target,) if eff.add else (), () if eff.add else (target,)))
        elif eff.add:
            add.append(target)
        else:
            delete.append(target)
    return tuple(dict.fromkeys(add)), tuple(dict.fromkeys(delete)), tuple(cond)


def _ground_condition(eff: LEffect, binding, static, static_true, get):
    """An effect condition's fluent atoms as indices ``(pos, neg)``, or None when it can never hold."""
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
    return (tuple(cpos), tuple(cneg)) if possible else None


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
