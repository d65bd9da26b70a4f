"""Fast Downward's normalised, instantiated task (on PDDL files) as the :class:`GroundTask` LAPKT takes.

Fast Downward's front end (:func:`vkc_up.planners.fd_route.fd_explore`) leaves three things our STRIPS
compilation (:func:`vkc_up.planners.strips.compile_strips`) does not take directly:

- derived atoms (the domain's ``:derived`` predicates, and the axioms the normaliser makes for universal
  and disjunctive conditions): every condition that names one is rewritten into the disjunction of the
  rules that derive it (a positive derived atom) or the conjunction of their negations (a negative one),
  expanding positive derived atoms recursively (a derivation that cycles back to an atom being
  expanded adds nothing: derived atoms are a least fixpoint) and negative ones when their rules' bodies
  name only basic atoms; an action with a disjunctive precondition becomes
  one ground action per disjunct, a conditional effect one effect per disjunct. Anything else (derived
  atoms defined by derived atoms under a negation, more than :data:`MAX_ALTERNATIVES` disjuncts)
  cannot be compiled to STRIPS here and raises :class:`PlanningError` naming the predicate;
- a goal that names a derived atom becomes helper actions :data:`GOAL_ACTION` (one per disjunct) that
  add the atom ``(vkc-up-goal)``, the new goal; plans drop them (:func:`plan_strings`);
- action costs: the LAPKT searches are unit-cost, so costs do not change the task they search.
"""

from __future__ import annotations

import itertools

from vkc_up.errors import PlanningError
from vkc_up.planners.strips import CondEffect, GroundAction, GroundTask

MAX_ALTERNATIVES = 4096
GOAL_ACTION = "vkc-up-goal"
GOAL_ATOM = "(vkc-up-goal)"


def _key(atom) -> tuple:
    return (atom.predicate, tuple(atom.args))


class _Compiler:
    """Derived atoms -> disjunctions of basic literals, and atom numbering."""

    def __init__(self, derived: set[str], axioms) -> None:
        self.derived = derived
        self.rules: dict[tuple, list[list]] = {}
        for ax in axioms:
            self.rules.setdefault(_key(ax.effect), []).append(list(ax.condition))
        self.atom_index: dict[tuple, int] = {}
        self.atoms: list[str] = []

    def idx(self, key: tuple) -> int:
        if key not in self.atom_index:
            self.atom_index[key] = len(self.atoms)
            self.atoms.append(f"({key[0]}{''.join(' ' + a for a in key[1])})")
        return self.atom_index[key]

    def _one(self, lit, path: frozenset) -> list[list[tuple[bool, tuple]]]:
        """The disjuncts (each a list of (positive, atom key)) of one literal; ``path`` holds the derived
        atoms being expanded (a derivation through one of them again is not well-founded: it adds none)."""
        key = _key(lit)
        if key[0] not in self.derived:
            return [[(not lit.negated, key)]]
        bodies = self.rules.get(key, [])
        if not lit.negated:
            if key in path:
                return []
            return [alt for body in bodies for alt in self.alternatives(body, path | {key})]
        for body in bodies:
            for b in body:
                if b.predicate in self.derived:
                    raise PlanningError(f"derived predicate {key[0]!r} is negated and defined by derived "
                                        f"predicate {b.predicate!r}; the LAPKT planners cannot compile it "
                                        f"to STRIPS (use fd)")
        choices = [[(b.negated, _key(b)) for b in body] for body in bodies]
        return self._product([[[c] for c in options] for options in choices], key[0])

    def _product(self, parts: list[list[list]], what: str) -> list[list]:
        total = 1
        for p in parts:
            total *= len(p)
            if total > MAX_ALTERNATIVES:
                raise PlanningError(f"the derived predicates ({what!r}) expand into more than "
                                    f"{MAX_ALTERNATIVES} STRIPS alternatives; use fd")
        out = []
        for combo in itertools.product(*parts):
            lits = dict.fromkeys(x for part in combo for x in part)
            if any((not pos, k) in lits for pos, k in lits):
                continue  # contradictory
            out.append(list(lits))
        return out

    def alternatives(self, lits, path: frozenset = frozenset()) -> list[list[tuple[bool, tuple]]]:
        """The disjuncts of a conjunction of FD literals, over basic atoms only."""
        if not any(lit.predicate in self.derived for lit in lits):
            return [[(not lit.negated, _key(lit)) for lit in lits]]
        what = next(lit.predicate for lit in lits if lit.predicate in self.derived)
        return self._product([self._one(lit, path) for lit in lits], what)

    def split(self, alt) -> tuple[tuple[int, ...], tuple[int, ...]]:
        return (tuple(self.idx(k) for pos, k in alt if pos), tuple(self.idx(k) for pos, k in alt if not pos))


def _effects(comp: _Compiler, act) -> tuple[list[int], list[int], list[CondEffect]]:
    add, delete, cond = [], [], []
    for effects, is_add in ((act.add_effects, True), (act.del_effects, False)):
        for conds, atom in effects:
            target = comp.idx(_key(atom))
            if not conds:
                (add if is_add else delete).append(target)
                continue
            for alt in comp.alternatives(conds):
                pos, neg = comp.split(alt)
                cond.append(CondEffect(pos, neg, (target,) if is_add else (), () if is_add else (target,)))
    return add, delete, cond


def ground_task(task, result) -> GroundTask:
    """The :class:`GroundTask` of Fast Downward's normalised ``task`` and its ``explore`` ``result``."""
    reachable, fluents, fd_actions, goal, axioms, _ = result
    derived = {a.name for a in task.axioms} | {ax.effect.predicate for ax in axioms}
    comp = _Compiler(derived, axioms)
    for fact in sorted(fluents, key=str):
        if fact.predicate not in derived:
            comp.idx(_key(fact))
    schema_of: dict[str, int] = {}
    actions: list[GroundAction] = []
    for act in fd_actions:
        parts = act.name.strip("()").split()
        schema = schema_of.setdefault(parts[0], len(schema_of))
        add, delete, cond = _effects(comp, act)
        for alt in comp.alternatives(act.precondition):
            pos, neg = comp.split(alt)
            actions.append(GroundAction(schema, tuple(parts[1:]), parts[0], pos, neg, tuple(add),
                                        tuple(delete), tuple(cond)))
    goal_pos: tuple[int, ...] = ()
    goal_neg: tuple[int, ...] = ()
    if goal is not None:
        alts = comp.alternatives(goal)
        if len(alts) == 1 and not any(g.predicate in derived for g in goal):
            goal_pos, goal_neg = comp.split(alts[0])
        else:
            target = comp.idx((GOAL_ACTION, ()))
            schema = len(schema_of)
            for alt in alts:
                pos, neg = comp.split(alt)
                actions.append(GroundAction(schema, (), GOAL_ACTION, pos, neg, (target,), ()))
            goal_pos = (target,)
    init = {comp.atom_index[k] for k in (_key(f) for f in task.init if hasattr(f, "predicate"))
            if k in comp.atom_index and k[0] not in derived}
    return GroundTask(comp.atoms, init, goal_pos, goal_neg, actions, bool(reachable) and goal is not None,
                      {"grounder": "fd-files", "ground_actions": len(actions), "atoms": len(comp.atoms)})


def plan_strings(ground_actions) -> list[str]:
    """The PDDL strings of a plan's ground actions, without the goal helper actions."""
    return [a.name for a in ground_actions if a.schema_name != GOAL_ACTION]
