"""A small lifted planning task of our own: what the encodings build, free of unified-planning.

The encodings (:mod:`vkc_up.domains.vkc`, :mod:`vkc_up.domains.conventional`) describe their domain
once, as a :class:`TaskModel`: typed predicates, actions with typed parameters whose preconditions and
effects are small expression trees (:class:`Atom`, :class:`Not`, :class:`And`, :class:`Or`,
:class:`Equals`; effects with a condition and ``forall`` variables), objects, initial atoms and goal
atoms. Two converters read it: :func:`vkc_up.domains.lifted_up.to_up` (the unified-planning ``Problem``
the Python API returns) and :func:`vkc_up.domains.lifted_pddl.to_pddl` (PDDL text for the command line,
which so never pays unified-planning's start-up).

The builder methods mirror unified-planning's (``add_precondition``, ``add_effect(atom, value,
condition=, forall=)``) so that an encoding reads the same whichever it targets. Everything keeps the
order in which it was added: the converters emit in that order, which keeps the exported files stable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from vkc_up.errors import TaskSpecError


@dataclass(frozen=True)
class Param:
    """A typed variable: an action parameter, a predicate's argument slot or a ``forall`` variable."""

    name: str
    type: str


#: An argument of an atom: a variable, or an object's name (in the initial state and the goal).
Term = Union[Param, str]


@dataclass(frozen=True)
class Atom:
    """``predicate(args...)``."""

    predicate: str
    args: tuple[Term, ...] = ()


@dataclass(frozen=True)
class Not:
    arg: "Expr"


@dataclass(frozen=True, init=False)
class And:
    args: tuple["Expr", ...]

    def __init__(self, *args: "Expr") -> None:
        object.__setattr__(self, "args", tuple(args))


@dataclass(frozen=True, init=False)
class Or:
    args: tuple["Expr", ...]

    def __init__(self, *args: "Expr") -> None:
        object.__setattr__(self, "args", tuple(args))


@dataclass(frozen=True)
class Equals:
    left: Term
    right: Term


Expr = Union[Atom, Not, And, Or, Equals]


@dataclass(frozen=True)
class Predicate:
    """A boolean predicate, false wherever the initial state does not set it; calling it makes an atom."""

    name: str
    params: tuple[Param, ...] = ()

    def __call__(self, *args: Term) -> Atom:
        if len(args) != len(self.params):
            raise TypeError(f"predicate {self.name} takes {len(self.params)} arguments, got {len(args)}")
        return Atom(self.name, tuple(args))


@dataclass(frozen=True)
class Effect:
    """Set ``atom`` to ``value``, for every binding of ``forall`` where ``condition`` (None: always) holds."""

    atom: Atom
    value: bool
    condition: Expr | None = None
    forall: tuple[Param, ...] = ()


@dataclass
class Action:
    """An action schema; built with :meth:`add_precondition` and :meth:`add_effect`."""

    name: str
    parameters: tuple[Param, ...]
    preconditions: list[Expr] = field(default_factory=list)
    effects: list[Effect] = field(default_factory=list)

    def add_precondition(self, expr: Expr) -> None:
        self.preconditions.append(expr)

    def add_effect(self, atom: Atom, value: bool, condition: Expr | None = None, forall=()) -> None:
        self.effects.append(Effect(atom, value, condition, tuple(forall)))


class TaskModel:
    """A typed lifted planning task (flat types, boolean predicates, instantaneous actions).

    Attributes:
        name: the problem name.
        predicates: name -> :class:`Predicate`, in declaration order.
        actions: the action schemas, in order.
        objects: object name -> type name, in order.
        init: the atoms true initially (set semantics, first-insertion order; all others are false).
        goals: the goal atoms (a conjunction).
    """

    def __init__(self, name: str) -> None:
        self.name = name
        self.predicates: dict[str, Predicate] = {}
        self.actions: list[Action] = []
        self.objects: dict[str, str] = {}
        self.init: dict[Atom, None] = {}
        self.goals: list[Atom] = []

    def add_predicate(self, name: str, **signature: str) -> Predicate:
        """Declare predicate ``name`` with arguments ``slot=type``; returns it."""
        pred = Predicate(name, tuple(Param(k, t) for k, t in signature.items()))
        self.predicates[name] = pred
        return pred

    def has_predicate(self, name: str) -> bool:
        return name in self.predicates

    def predicate(self, name: str) -> Predicate:
        return self.predicates[name]

    def add_action(self, name: str, **parameters: str) -> Action:
        """A new action ``name`` with parameters ``name=type``, added to the task; returns it."""
        action = Action(name, tuple(Param(k, t) for k, t in parameters.items()))
        self.actions.append(action)
        return action

    def add_objects(self, names, type_name: str) -> None:
        for name in names:
            if name in self.objects:
                raise TaskSpecError(f"problem {self.name!r}: object name {name!r} used twice")
            self.objects[name] = type_name

    def add_init(self, atom: Atom) -> None:
        """Make ``atom`` (of object names) true in the initial state."""
        self.init.setdefault(atom, None)

    def add_goal(self, atom: Atom) -> None:
        self.goals.append(atom)

    @property
    def types(self) -> list[str]:
        """The type names in order of first use: predicates, action parameters, ``forall`` variables,
        objects (the order unified-planning's ``Problem`` declares them in)."""
        seen: dict[str, None] = {}
        for pred in self.predicates.values():
            seen.update((p.type, None) for p in pred.params)
        for action in self.actions:
            seen.update((p.type, None) for p in action.parameters)
            for eff in action.effects:
                seen.update((p.type, None) for p in eff.forall)
        seen.update((t, None) for t in self.objects.values())
        return list(seen)
