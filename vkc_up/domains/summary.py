"""What a generated domain contains: its actions and predicates, read from the UP problem (paper Table I).

``describe_problem(build_problem(arena(), "conventional"))`` gives the counts the paper's Table I
compares, produced from the generated domains rather than typed.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class DomainSummary:
    """Actions and predicates of a UP problem's domain.

    Attributes:
        name: the problem name.
        actions: action name -> parameter count.
        predicates: fluent name -> arity.
        dynamic: the fluents some action changes; the others are static (given by the task).
        objects: number of objects.
    """

    name: str
    actions: dict[str, int] = field(default_factory=dict)
    predicates: dict[str, int] = field(default_factory=dict)
    dynamic: tuple[str, ...] = ()
    objects: int = 0

    @property
    def static(self) -> tuple[str, ...]:
        return tuple(p for p in self.predicates if p not in self.dynamic)

    def to_dict(self) -> dict:
        return {"name": self.name, "actions": dict(self.actions), "predicates": dict(self.predicates),
                "dynamic": list(self.dynamic), "static": list(self.static), "objects": self.objects,
                "n_actions": len(self.actions), "n_predicates": len(self.predicates)}


def describe_problem(problem) -> DomainSummary:
    """Summarise ``problem`` (a :class:`unified_planning.model.Problem`)."""
    changed: set[str] = set()
    for action in problem.actions:
        for eff in action.effects:
            changed.add(eff.fluent.fluent().name)
    return DomainSummary(
        name=problem.name,
        actions={a.name: len(a.parameters) for a in problem.actions},
        predicates={f.name: f.arity for f in problem.fluents},
        dynamic=tuple(f.name for f in problem.fluents if f.name in changed),
        objects=len(list(problem.all_objects)),
    )
