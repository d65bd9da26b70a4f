"""The independent plan check for PDDL files: a small simulator on our own parse of the files.

Every plan a planner returns for user files is replayed here before it is called ``solved``. The check
must not share the parse the search used, or it would accept the search's misreadings (unified-planning
1.3.0 drops the outer condition of ``(when C (forall (?x) (when D E)))`` and its validator, working on
that same parse, accepts the wrong plans). So it reads neither UP's nor Fast Downward's model: it runs
on the s-expressions of :mod:`vkc_up.planners.pddl_text` and implements the PDDL semantics directly —
conditions (``and or not imply exists forall =``, typed quantifiers over objects and constants),
effects (``forall`` and ``when`` at any nesting, evaluated in the state before the action, deletes
before adds), derived predicates (stratified least fixpoint per state) and ``total-cost``.
VAL, the usual independent validator, is not installable with pip; a simulator of a few hundred lines
written from the language definition is easier to trust than a second general-purpose parser.

The first failing step and the unmet condition (with the step's objects substituted) are named in
the :class:`~vkc_up.errors.PlanningError`.
"""

from __future__ import annotations

import itertools

from vkc_up.errors import PlanningError
from vkc_up.planners.pddl_text import Domain, Problem, SList, action_parts, typed_list, unparse

Atom = tuple  # (predicate, arg, ...)


class PlanChecker:
    """Simulate plans of one domain and problem (both already checked by ``pddl_text.check_pair``)."""

    def __init__(self, domain: Domain, problem: Problem) -> None:
        self.domain, self.problem = domain, problem
        self.objects = {**domain.constants, **problem.objects}
        self.parents = domain.types
        self.by_type: dict[str, list[str]] = {}
        self.actions = {name: action_parts(sec, domain.file.path) for name, sec in domain.actions.items()}
        self.rules = [(sec[1][0], typed_list(sec[1][1:], domain.file.path, sec.line), sec[2])
                      for sec in domain.derived]
        self.derived = {r[0] for r in self.rules}
        self.strata = self._strata()
        init = set()
        for fact in problem.init:
            if isinstance(fact, SList) and fact and fact[0] not in ("=", "not"):
                init.add(tuple(fact))
        self.init = frozenset(init)

    # -- types and objects ------------------------------------------------------------------------
    def _is_a(self, kind: str, target: str) -> bool:
        while True:
            if kind == target:
                return True
            if kind == "object" or kind not in self.parents:
                return target == "object"
            kind = self.parents[kind]

    def of_type(self, kind: str) -> list[str]:
        """The objects and constants of type ``kind`` (``either:a,b`` for a union), sorted."""
        if kind not in self.by_type:
            targets = kind[len("either:"):].split(",") if kind.startswith("either:") else [kind]
            self.by_type[kind] = sorted(o for o, t in self.objects.items()
                                        if any(self._is_a(t2, g) for g in targets
                                               for t2 in (t[len("either:"):].split(",")
                                                          if t.startswith("either:") else [t])))
        return self.by_type[kind]

    def bindings(self, params: list[tuple[str, str]], binding: dict[str, str]):
        """Every extension of ``binding`` to the typed variables ``params``."""
        names = [v for v, _ in params]
        for values in itertools.product(*(self.of_type(t) for _, t in params)):
            yield {**binding, **dict(zip(names, values))}

    # -- derived predicates -----------------------------------------------------------------------
    def _strata(self) -> dict[str, int]:
        level = dict.fromkeys(self.derived, 0)

        def uses(node, negated, out):
            if isinstance(node, SList) and node:
                head = node[0]
                if head in self.derived:
                    out.append((head, negated))
                neg = negated or head in ("not", "imply", "forall")
                for child in node[1:]:
                    uses(child, neg, out)

        deps = []
        for head, _, body in self.rules:
            found: list = []
            uses(body, False, found)
            deps += [(head, q, neg) for q, neg in found]
        for _ in range(len(level) + 1):
            changed = False
            for head, q, neg in deps:
                need = level[q] + (1 if neg else 0)
                if level[head] < need:
                    level[head], changed = need, True
            if not changed:
                return level
        raise PlanningError(f"{self.domain.file.path}: the derived predicates are not stratified")

    def close(self, state: frozenset) -> frozenset:
        """``state`` with every derived atom that holds in it (stratum by stratum, least fixpoint)."""
        if not self.rules:
            return state
        facts = set(state)
        for stratum in sorted(set(self.strata.values())):
            rules = [r for r in self.rules if self.strata[r[0]] == stratum]
            changed = True
            while changed:
                changed = False
                for head, params, body in rules:
                    for b in self.bindings(params, {}):
                        atom = (head, *(b[v] for v, _ in params))
                        if atom not in facts and self.holds(body, facts, b):
                            facts.add(atom)
                            changed = True
        return frozenset(facts)

    # -- conditions and effects -------------------------------------------------------------------
    def holds(self, node, state, b: dict[str, str]) -> bool:
        """Whether condition ``node`` holds in ``state`` under variable binding ``b``."""
        if not node:
            return True
        head = node[0]
        if head == "and":
            return all(self.holds(c, state, b) for c in node[1:])
        if head == "or":
            return any(self.holds(c, state, b) for c in node[1:])
        if head == "not":
            return not self.holds(node[1], state, b)
        if head == "imply":
            return not self.holds(node[1], state, b) or self.holds(node[2], state, b)
        if head in ("exists", "forall"):
            params = typed_list(list(node[1]), self.domain.file.path, node.line)
            test = any if head == "exists" else all
            return test(self.holds(node[2], state, b2) for b2 in self.bindings(params, b))
        if head == "=":
            return b.get(node[1], node[1]) == b.get(node[2], node[2])
        return (head, *(b.get(a, a) for a in node[1:])) in state

    def unmet(self, node, state, b: dict[str, str]) -> str:
        """The first conjunct of ``node`` (a false condition) that is false, as PDDL text."""
        if node and node[0] == "and":
            for child in node[1:]:
                if not self.holds(child, state, b):
                    return self.unmet(child, state, b)
        return unparse(node, b)

    def effects(self, node, state, b: dict[str, str], adds: set, dels: set) -> None:
        """Collect the atoms effect ``node`` adds and deletes when applied in ``state``."""
        if not node:
            return
        head = node[0]
        if head == "and":
            for child in node[1:]:
                self.effects(child, state, b, adds, dels)
        elif head == "forall":
            params = typed_list(list(node[1]), self.domain.file.path, node.line)
            for b2 in self.bindings(params, b):
                self.effects(node[2], state, b2, adds, dels)
        elif head == "when":
            if self.holds(node[1], state, b):
                self.effects(node[2], state, b, adds, dels)
        elif head == "not":
            dels.add((node[1][0], *(b.get(a, a) for a in node[1][1:])))
        elif head == "increase":
            return  # total-cost: action costs do not change which plans are valid
        else:
            adds.add((head, *(b.get(a, a) for a in node[1:])))

    # -- plans ------------------------------------------------------------------------------------
    def _step(self, text: str, number: int):
        parts = text.strip().strip("()").lower().split()
        if not parts or parts[0] not in self.actions:
            raise PlanningError(f"plan step {number} {text}: no action {parts[0] if parts else ''!r} "
                                f"in {self.domain.file.path}")
        params, pre, eff = self.actions[parts[0]]
        args = parts[1:]
        if len(args) != len(params):
            raise PlanningError(f"plan step {number} {text}: action {parts[0]!r} takes {len(params)} "
                                f"arguments, got {len(args)}")
        for (var, kind), arg in zip(params, args):
            if arg not in self.of_type(kind):
                raise PlanningError(f"plan step {number} {text}: {arg!r} is not an object of type "
                                    f"{kind!r} (parameter {var})")
        return dict(zip((v for v, _ in params), args)), pre, eff

    def check(self, plan: list[str]) -> None:
        """Replay ``plan`` (``"(action arg ...)"`` strings) from the initial state; raise PlanningError
        naming the first step whose precondition fails, or the goal condition left unmet."""
        state = self.close(self.init)
        for number, text in enumerate(plan, 1):
            b, pre, eff = self._step(text, number)
            if not self.holds(pre, state, b):
                raise PlanningError(f"plan step {number} {text}: precondition {self.unmet(pre, state, b)} "
                                    f"is false")
            adds: set = set()
            dels: set = set()
            self.effects(eff, state, b, adds, dels)
            state = self.close(frozenset((state - dels) | adds) - self._derived_atoms(state))
        if not self.holds(self.problem.goal, state, {}):
            raise PlanningError(f"the plan ({len(plan)} steps) does not reach the goal: "
                                f"{self.unmet(self.problem.goal, state, {})} is false at the end")

    def _derived_atoms(self, state) -> frozenset:
        return frozenset(a for a in state if a[0] in self.derived)


def check_plan(domain: Domain, problem: Problem, plan: list[str]) -> None:
    """:meth:`PlanChecker.check` in one call."""
    PlanChecker(domain, problem).check(plan)
