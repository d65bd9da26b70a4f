""":func:`to_pddl`: a :class:`~vkc_up.domains.lifted.TaskModel` as PDDL domain and problem text.

The text is what unified-planning's ``PDDLWriter`` writes for :func:`~vkc_up.domains.lifted_up.to_up`
of the same task -- layout, requirements, and the names (lower case; a PDDL keyword gets a trailing
``_``; a name already taken gets ``_0``, ``_1``, ... in the order the writer meets them) -- so that
``vkc-up export``, the sample files and the Python API's ``PDDLWriter`` agree to the byte, while the
command line writes PDDL without importing unified-planning. :class:`PddlNames` maps written names back
to the task's (:meth:`PddlNames.plan_in_model_names`), since Fast Downward reports plans in lower case.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from vkc_up.domains import lifted as lt

__all__ = ["PddlNames", "PddlText", "to_pddl", "write_pddl"]

#: Words a PDDL name may not be (unified-planning's list for untimed PDDL).
PDDL_KEYWORDS = frozenset({
    "define", "domain", "requirements", "types", "constants", "predicates", "problem", "either",
    "number", "action", "parameters", "precondition", "effect", "and", "forall", "or", "not", "imply",
    "exists", "scale-up", "scale-down", "increase", "decrease", "derived", "objects", "init", "goal",
    "when", "metric", "minimize", "maximize", "total-time", "strips", "negative-preconditions",
    "typing", "disjunctive-preconditions", "equality", "existential-preconditions",
    "universal-preconditions", "quantified-preconditions", "conditional-effects", "fluents", "adl",
    "durative-actions", "derived-predicates", "timed-initial-literals", "timed-initial-effects",
    "contingent", "time", "continuous-effects",
})
#: The letter a name that does not start with one gets in front, by kind of item.
_INITIAL_LETTER = {"action": "a", "pred": "f", "param": "p", "object": "o", "problem": "p"}
_STARTS_WITH_LETTER = re.compile(r"^[a-zA-Z]+.*")
_INVALID = re.compile(r"[^0-9a-zA-Z_-]")


def pddl_word(name: str, kind: str) -> str:
    """``name`` made a valid PDDL word (before making it unique), ``?``-prefixed for variables."""
    word = name.lower()
    if _STARTS_WITH_LETTER.match(word) is None:
        word = f"{_INITIAL_LETTER.get(kind, 'x')}_{word}"
    word = _INVALID.sub("_", word)
    while word in PDDL_KEYWORDS:
        word = f"{word}_"
    return f"?{word}" if kind in ("param", "var") else word


class PddlNames:
    """The unique PDDL name of every item of one task, given in the order the writer asks for them.

    An item is ``(kind, name)`` or, for variables, ``(kind, name, type)``: two variables of the same
    name and type are one item wherever they appear (a predicate's slot and an action's parameter).
    """

    def __init__(self, model: lt.TaskModel) -> None:
        self.taken = set(model.predicates) | set(model.objects) | {a.name for a in model.actions}
        self.taken |= set(model.types)
        self.written: dict[tuple, str] = {}
        self.items: dict[str, tuple] = {}

    def __call__(self, kind: str, name: str, type_name: str | None = None) -> str:
        item = (kind, name) if type_name is None else (kind, name, type_name)
        if item in self.written:
            return self.written[item]
        word = pddl_word(name, kind)
        new = word
        if word != name or word in self.items:
            count = 0
            while new in self.taken or new in self.items:
                new = f"{word}_{count}"
                count += 1
        self.written[item] = new
        self.items[new] = item
        return new

    def plan_in_model_names(self, plan: list[str]) -> list[str]:
        """``plan`` (``(action arg ...)`` strings of written names, in any case) in the task's names."""
        lower = {word.lower(): item[1] for word, item in self.items.items()
                 if item[0] in ("action", "object")}
        out = []
        for text in plan:
            words = text.strip().strip("()").split()
            out.append("(" + " ".join(lower.get(w.lower(), w) for w in words) + ")")
        return out


class _Writer:
    def __init__(self, model: lt.TaskModel) -> None:
        self.model = model
        self.names = PddlNames(model)

    def term(self, t: lt.Term) -> str:
        return self.names("param", t.name, t.type) if isinstance(t, lt.Param) else self.names("object", t)

    def atom(self, a: lt.Atom) -> str:
        args = [self.term(t) for t in a.args]
        return f"({self.names('pred', a.predicate)}{' ' if args else ''}{' '.join(args)})"

    def expr(self, e: lt.Expr, variables: frozenset = frozenset()) -> str:
        """``e`` as PDDL; ``variables``: the names bound by an enclosing ``forall``."""
        if isinstance(e, lt.Atom):
            args = [self.names("var", t.name, t.type) if isinstance(t, lt.Param) and t.name in variables
                    else self.term(t) for t in e.args]
            return f"({self.names('pred', e.predicate)}{' ' if args else ''}{' '.join(args)})"
        if isinstance(e, lt.Not):
            return f"(not {self.expr(e.arg, variables)})"
        if isinstance(e, (lt.And, lt.Or)):
            word = "and" if isinstance(e, lt.And) else "or"
            args = [self.expr(a, variables) for a in _flat(e)]
            return args[0] if len(args) == 1 else f"({word} {' '.join(args)})"
        if isinstance(e, lt.Equals):
            return f"(= {self.term(e.left)} {self.term(e.right)})"
        raise TypeError(f"not a lifted expression: {e!r}")

    def effect(self, eff: lt.Effect) -> str:
        bound = frozenset(v.name for v in eff.forall)
        head = ""
        if eff.forall:
            head = "(forall (" + " ".join(f"{self.names('var', v.name, v.type)} - {self.names('type', v.type)}"
                                          for v in eff.forall) + ")"
        text = head
        if eff.condition is not None:
            text += f" (when {self.expr(eff.condition, bound)}"
        atom = self.expr(eff.atom, bound)
        text += f" {atom}" if eff.value else f" (not {atom})"
        return text + (")" if eff.condition is not None else "") + (")" if eff.forall else "")

    def action(self, a: lt.Action) -> str:
        out = f" (:action {self.names('action', a.name)}\n  :parameters ("
        out += "".join(f" {self.term(p)} - {self.names('type', p.type)}" for p in a.parameters) + ")"
        if a.preconditions:
            pres = []
            for p in a.preconditions:
                pres.extend(_flat(p) if isinstance(p, lt.And) else [p])
            out += f"\n  :precondition (and {' '.join(self.expr(p) for p in pres)})"
        if a.effects:
            out += "\n  :effect (and" + "".join(self.effect(e) for e in a.effects) + ")"
        return out + ")\n"

    def domain(self) -> str:
        m = self.model
        out = f"(define (domain {pddl_word(m.name, 'problem')}-domain)\n"
        out += f" (:requirements {' '.join(requirements(m))})\n"
        types = [self.names("type", t) for t in m.types if t != "object"]
        out += f" (:types {' '.join(types)})\n" if types else ""
        preds = []
        for p in m.predicates.values():  # the slots are named before the predicate, as UP's writer does
            slots = "".join(f" {self.term(s)} - {self.names('type', s.type)}" for s in p.params)
            preds.append(f"({self.names('pred', p.name)}{slots})")
        if preds:
            out += " (:predicates \n             " + "\n             ".join(preds) + "\n )\n"
        return out + "".join(self.action(a) for a in m.actions) + ")\n"

    def problem(self) -> str:
        m = self.model
        name = pddl_word(m.name, "problem")
        out = f"(define (problem {name}-problem)\n (:domain {name}-domain)\n"
        if m.types:
            out += " (:objects"
            for t in m.types:
                objs = [self.names("object", o) for o, ot in m.objects.items() if ot == t]
                if objs:
                    out += f"\n   {' '.join(objs)} - {self.names('type', t)}"
            out += "\n )\n"
        out += " (:init" + "".join(f"\n              {self.atom(a)}" for a in m.init) + "\n )\n"
        goals = "\n           ".join(self.atom(g) for g in m.goals)
        return out + f" (:goal (and \n           {goals}\n        )\n )\n)\n"


def _flat(e: lt.And | lt.Or) -> list[lt.Expr]:
    """The arguments of ``e`` with nested connectives of the same kind spliced in."""
    out: list[lt.Expr] = []
    for a in e.args:
        out.extend(_flat(a) if type(a) is type(e) else [a])
    return out


def _walk(e: lt.Expr):
    yield e
    for child in (e.args if isinstance(e, (lt.And, lt.Or)) else (e.arg,) if isinstance(e, lt.Not) else ()):
        yield from _walk(child)


def requirements(model: lt.TaskModel) -> list[str]:
    """The ``:requirements`` of ``model``, from the constructs its conditions and effects use."""
    conditions = list(model.goals)
    conditional = False
    for a in model.actions:
        conditions += a.preconditions
        conditions += [e.condition for e in a.effects if e.condition is not None]
        conditional = conditional or any(e.condition is not None for e in a.effects)
    nodes = [n for c in conditions for n in _walk(c)]
    out = [":strips"]
    out += [":typing"] if model.types else []
    out += [":negative-preconditions"] if any(isinstance(n, lt.Not) for n in nodes) else []
    out += [":disjunctive-preconditions"] if any(isinstance(n, lt.Or) for n in nodes) else []
    out += [":equality"] if any(isinstance(n, lt.Equals) for n in nodes) else []
    return out + ([":conditional-effects"] if conditional else [])


@dataclass(frozen=True)
class PddlText:
    """The PDDL of one task and the names it was written with.

    Attributes:
        domain / problem: the texts.
        names: the written names (:meth:`PddlNames.plan_in_model_names` reads a plan back).
    """

    domain: str
    problem: str
    names: PddlNames


def write_pddl(model: lt.TaskModel) -> PddlText:
    """The PDDL of ``model`` with its names; the problem names its domain as the domain text does."""
    writer = _Writer(model)
    domain = writer.domain()  # first: the domain meets the names first, as in UP's writer
    return PddlText(domain, writer.problem(), writer.names)


def to_pddl(model: lt.TaskModel) -> tuple[str, str]:
    """``(domain_text, problem_text)`` of ``model``."""
    text = write_pddl(model)
    return text.domain, text.problem
