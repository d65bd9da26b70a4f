"""The plan check for unified-planning problems: a small simulator on the user's own ``Problem``.

A width-search plan is found on our reading of the problem (:mod:`vkc_up.planners.up_reader`, UP's
quantifier and disjunction compilers, the grounder, the STRIPS compilation); this check reads none of
that. It walks the UP expressions of the problem the user gave, action by action: every precondition
holds in the state before the step (objects substituted for the parameters; ``and or not implies iff
= exists forall`` over typed objects), every effect's condition and value are evaluated in that state,
deletes are applied before adds (PDDL's semantics), and the goals hold at the end. The first failing
step and its unmet condition are named in the :class:`~vkc_up.errors.PlanningError`.

It covers classical problems with Boolean fluents, the kind the width-search planners accept. Anything
else (numeric fluents, increase / decrease effects, an expression kind it does not know) is
:class:`Unsupported`, and :func:`vkc_up.planners.validate.validate_plan` hands the plan to UP's
sequential plan validator instead. It is much cheaper than that validator because it evaluates
the expressions directly, with no simplifier or state machinery per step.
"""

from __future__ import annotations

import itertools

from vkc_up.errors import PlanningError

Atom = tuple  # (fluent name, object name, ...)


class Unsupported(Exception):
    """The problem uses something this simulator does not cover (UP's validator then checks the plan)."""


class _Failed(Exception):
    """A precondition that does not hold (``node``, the failing conjunct)."""

    def __init__(self, node) -> None:
        super().__init__(str(node))
        self.node = node


class PlanSimulator:
    """Replays sequential plans of one UP problem (see the module docstring)."""

    def __init__(self, problem) -> None:
        for fluent in problem.fluents:
            if not fluent.type.is_bool_type():
                raise Unsupported(f"fluent {fluent.name} is not Boolean")
        self.problem = problem
        self._objects: dict = {}
        self.init = self._initial_state()

    def objects_of(self, kind) -> list[str]:
        """The names of the objects of UP type ``kind`` (sub-types included), in the problem's order."""
        key = str(kind)
        if key not in self._objects:
            self._objects[key] = [o.name for o in self.problem.objects(kind)]
        return self._objects[key]

    def _initial_state(self) -> frozenset:
        problem = self.problem
        true: set[Atom] = set()
        false: set[Atom] = set()
        for fexp, value in problem.explicit_initial_values.items():
            if not value.is_bool_constant():
                raise Unsupported(f"initial value {value} of {fexp} is not a Boolean constant")
            (true if value.bool_constant_value() else false).add(self.atom(fexp, {}))
        for fluent, default in problem.fluents_defaults.items():
            if default.is_bool_constant() and default.bool_constant_value():
                kinds = [self.objects_of(p.type) for p in fluent.signature]
                for args in itertools.product(*kinds):
                    atom = (fluent.name, *args)
                    if atom not in false:
                        true.add(atom)
        return frozenset(true)

    # -- expressions -------------------------------------------------------------------------------
    def value(self, node, b: dict) -> str:
        """The object an object-valued expression names (a parameter, variable or object constant)."""
        if node.is_parameter_exp():
            return b[node.parameter().name]
        if node.is_variable_exp():
            return b[node.variable().name]
        if node.is_object_exp():
            return node.object().name
        raise Unsupported(f"object expression {node}")

    def atom(self, node, b: dict) -> Atom:
        return (node.fluent().name, *(self.value(a, b) for a in node.args))

    def holds(self, node, state, b: dict) -> bool:
        """Whether Boolean expression ``node`` holds in ``state`` under the binding ``b``."""
        if node.is_fluent_exp():
            return self.atom(node, b) in state
        if node.is_and():
            return all(self.holds(a, state, b) for a in node.args)
        if node.is_or():
            return any(self.holds(a, state, b) for a in node.args)
        if node.is_not():
            return not self.holds(node.arg(0), state, b)
        if node.is_bool_constant():
            return node.bool_constant_value()
        if node.is_equals():
            return self.value(node.arg(0), b) == self.value(node.arg(1), b)
        if node.is_implies():
            return not self.holds(node.arg(0), state, b) or self.holds(node.arg(1), state, b)
        if node.is_iff():
            return self.holds(node.arg(0), state, b) == self.holds(node.arg(1), state, b)
        if node.is_exists() or node.is_forall():
            test = any if node.is_exists() else all
            return test(self.holds(node.arg(0), state, ext) for ext in self._extensions(node.variables(), b))
        raise Unsupported(f"condition {node}")

    def _extensions(self, variables, b: dict):
        names = [v.name for v in variables]
        for values in itertools.product(*(self.objects_of(v.type) for v in variables)):
            yield {**b, **dict(zip(names, values))}

    def _show(self, node, ai) -> str:
        """``node`` with the step's objects in place of its action's parameters."""
        env = self.problem.environment
        em = env.expression_manager
        subs = {em.ParameterExp(p): v for p, v in zip(ai.action.parameters, ai.actual_parameters)}
        return str(env.substituter.substitute(node, subs))

    # -- plans --------------------------------------------------------------------------------------
    def _unmet(self, node, state, b: dict):
        """The conjunct of ``node`` that fails (the whole condition if it is not a conjunction)."""
        if node.is_and():
            for a in node.args:
                if not self.holds(a, state, b):
                    return self._unmet(a, state, b)
        return node

    def step(self, state: frozenset, action, b: dict) -> frozenset:
        """The state after ``action`` with parameter binding ``b``; raises :class:`_Failed`."""
        for pre in action.preconditions:
            if not self.holds(pre, state, b):
                raise _Failed(self._unmet(pre, state, b))
        adds: set[Atom] = set()
        dels: set[Atom] = set()
        for eff in action.effects:
            if not eff.is_assignment():
                raise Unsupported(f"effect {eff}")
            for eb in self._extensions(eff.forall, b) if eff.is_forall() else (b,):
                if eff.is_conditional() and not self.holds(eff.condition, state, eb):
                    continue
                (adds if self.holds(eff.value, state, eb) else dels).add(self.atom(eff.fluent, eb))
        return (state - dels) | adds

    def check(self, up_plan) -> None:
        """Replay ``up_plan``; raises :class:`PlanningError` naming the failing step and condition."""
        state = self.init
        for k, ai in enumerate(up_plan.actions, 1):
            action = ai.action
            own = self.problem.action(action.name) if self.problem.has_action(action.name) else None
            if own is not action and own != action:  # identity first: equality compares the bodies
                raise PlanningError(f"step {k} {_show_step(ai)}: {action.name} is not an action of the problem")
            if len(ai.actual_parameters) != len(action.parameters):
                raise PlanningError(f"step {k} {_show_step(ai)}: {len(ai.actual_parameters)} arguments "
                                    f"for the {len(action.parameters)} parameters of {action.name}")
            b = {p.name: self.value(v, {}) for p, v in zip(action.parameters, ai.actual_parameters)}
            for p in action.parameters:
                if b[p.name] not in self.objects_of(p.type):
                    raise PlanningError(f"step {k} {_show_step(ai)}: {b[p.name]} is not of type {p.type}")
            try:
                state = self.step(state, action, b)
            except _Failed as err:
                raise PlanningError(f"step {k} {_show_step(ai)}: precondition {self._show(err.node, ai)} "
                                    "does not hold") from None
        for goal in self.problem.goals:
            if not self.holds(goal, state, {}):
                raise PlanningError(f"after the last step ({len(up_plan.actions)} steps): goal "
                                    f"{self._unmet(goal, state, {})} does not hold")


def _show_step(ai) -> str:
    args = " ".join(str(p) for p in ai.actual_parameters)
    return f"({ai.action.name}{' ' + args if args else ''})"
