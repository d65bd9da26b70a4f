""":func:`to_up`: a :class:`~vkc_up.domains.lifted.TaskModel` as a unified-planning ``Problem``.

The mapping is one to one: a predicate is a boolean ``Fluent`` (default false) with the same name and
signature, an action an ``InstantaneousAction`` with the same parameters, preconditions and effects
(``forall`` variables become UP ``Variable`` objects), every object an ``Object`` of its ``UserType``.
"""

from __future__ import annotations

from unified_planning.model import Fluent, InstantaneousAction, Object, Problem, Variable
from unified_planning.shortcuts import BoolType, UserType

from vkc_up.domains import lifted as lt

__all__ = ["to_up"]


class _Converter:
    """Expressions of one task: types, fluents and objects made once and shared by every expression."""

    def __init__(self, model: lt.TaskModel, pb: Problem) -> None:
        self.pb = pb
        self.em = pb.environment.expression_manager
        self.types = {name: UserType(name) for name in model.types}
        self.fluents = {}
        for pred in model.predicates.values():
            sig = {p.name: self.types[p.type] for p in pred.params}
            self.fluents[pred.name] = Fluent(pred.name, BoolType(), **sig)
        self.objects = {name: Object(name, self.types[t]) for name, t in model.objects.items()}
        self.object_exps = {name: self.em.ObjectExp(o) for name, o in self.objects.items()}

    def term(self, term: lt.Term, scope: dict):
        return scope[term.name] if isinstance(term, lt.Param) else self.object_exps[term]

    def expr(self, e: lt.Expr, scope: dict):
        """UP expression of ``e``; ``scope`` maps variable names to UP parameters or variables."""
        em = self.em
        if isinstance(e, lt.Atom):
            return self.fluents[e.predicate](*(self.term(a, scope) for a in e.args))
        if isinstance(e, lt.Not):
            return em.Not(self.expr(e.arg, scope))
        if isinstance(e, lt.And):
            return em.And(*(self.expr(a, scope) for a in e.args))
        if isinstance(e, lt.Or):
            return em.Or(*(self.expr(a, scope) for a in e.args))
        if isinstance(e, lt.Equals):
            return em.Equals(self.term(e.left, scope), self.term(e.right, scope))
        raise TypeError(f"not a lifted expression: {e!r}")

    def action(self, action: lt.Action) -> InstantaneousAction:
        act = InstantaneousAction(action.name, **{p.name: self.types[p.type] for p in action.parameters})
        scope = {p.name: p for p in act.parameters}
        for pre in action.preconditions:
            act.add_precondition(self.expr(pre, scope))
        for eff in action.effects:
            variables = [Variable(v.name, self.types[v.type]) for v in eff.forall]
            inner = scope | {v.name: v for v in variables}
            kwargs = {} if eff.condition is None else {"condition": self.expr(eff.condition, inner)}
            act.add_effect(self.expr(eff.atom, inner), eff.value, forall=variables, **kwargs)
        return act


def to_up(model: lt.TaskModel) -> Problem:
    """The unified-planning ``Problem`` of ``model`` (names, signatures and order as in the model)."""
    pb = Problem(model.name)
    conv = _Converter(model, pb)
    for fluent in conv.fluents.values():
        pb.add_fluent(fluent, default_initial_value=False)
    for action in model.actions:
        pb.add_action(conv.action(action))
    pb.add_objects(conv.objects.values())
    for atom in model.init:
        pb.set_initial_value(conv.expr(atom, {}), True)
    for atom in model.goals:
        pb.add_goal(conv.expr(atom, {}))
    return pb
