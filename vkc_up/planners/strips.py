"""Ground tasks and their compilation to the plain STRIPS that LAPKT's planners accept.

A :class:`GroundTask` is what a grounder (:mod:`vkc_up.planners.grounding`) produces: ground actions
with positive and negative preconditions on fluent atoms and (conditional) add / delete effects; static
facts and equalities have already been evaluated away. :func:`compile_strips` turns it into a
:class:`StripsTask` with positive preconditions and unconditional effects only:

- every atom ``p`` used negatively (in a precondition, an effect condition or the goal) gets a
  complementary atom ``(not p)``, true in the initial state iff ``p`` is not, added whenever ``p`` is
  deleted and deleted whenever ``p`` is added;
- an action with conditional effects ``c_i -> e_i`` becomes one STRIPS action per combination of
  "fires" / "does not fire" of each effect, the latter split into the disjoint cases
  ``L_1 .. L_{j-1}, not L_j`` of its condition ``L_1 and .. and L_n``; contradictory combinations are
  dropped;
- an atom both added and deleted by one action is added (PDDL's delete-then-add semantics);
- LAPKT segfaults on an action without preconditions and on an empty initial state, so when either
  occurs an atom ``(vkc-up-true)``, true initially and never deleted, is added to the initial state and
  becomes the precondition of every action that had none.

Nothing here imports LAPKT: :meth:`StripsTask.to_lapkt` gives the plain lists sent to the worker.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from vkc_up.errors import PlanningError

MAX_VARIANTS_PER_ACTION = 4096
TRUE_ATOM = "(vkc-up-true)"


@dataclass(frozen=True)
class CondEffect:
    """A conditional effect: if ``pos`` are true and ``neg`` false, add ``add`` and delete ``delete``."""

    pos: tuple[int, ...]
    neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]


@dataclass(slots=True)
class GroundAction:
    """One reachable ground action of the planning task.

    Attributes:
        schema: the index of the lifted action (in the grounder's list) it instantiates.
        args: the object names bound to the lifted action's parameters, in order.
        schema_name: the lifted action's name.
        pre / neg: atoms that must be true / false.
        add / delete: unconditional effects.
        cond: conditional effects.
    """

    schema: int
    args: tuple[str, ...]
    schema_name: str
    pre: tuple[int, ...]
    neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    cond: tuple[CondEffect, ...] = ()

    @property
    def name(self) -> str:
        """The PDDL form, e.g. ``"(pick-vkc ball_3 table_5 vkc)"``."""
        return f"({self.schema_name}{''.join(' ' + a for a in self.args)})"


@dataclass
class GroundTask:
    """A grounded planning task over the fluent atoms ``atoms`` (names like ``"(on ball_1 table_2)"``).

    ``goal_reachable`` is False when the grounder proved the goal relaxed-unreachable (a goal atom no
    action can ever add): the task is then unsolvable and no search is needed.
    """

    atoms: list[str]
    init: set[int]
    goal_pos: tuple[int, ...]
    goal_neg: tuple[int, ...]
    actions: list[GroundAction]
    goal_reachable: bool = True
    stats: dict = field(default_factory=dict)


@dataclass
class StripsTask:
    """Positive-precondition, unconditional STRIPS, ready for LAPKT.

    ``action_origin[i]`` is the index in :attr:`GroundTask.actions` of STRIPS action ``i``; STRIPS
    action ``i`` is named ``a<i>`` for LAPKT (names are only ever used to map LAPKT's plan back).
    """

    atoms: list[str]
    actions: list[tuple[str, tuple[int, ...], tuple[int, ...], tuple[int, ...]]]
    action_origin: list[int]
    init: list[int]
    goal: list[int]

    def to_lapkt(self) -> dict:
        """The plain-list form the LAPKT worker reads."""
        return {
            "atoms": self.atoms,
            "actions": self.actions,
            "init": self.init,
            "goal": self.goal,
        }

    def goal_holds_initially(self) -> bool:
        init = set(self.init)
        return all(g in init for g in self.goal)


def _variants(action: GroundAction):
    """Yield (pos, neg, add, delete) of the unconditional actions an action with conditional effects
    compiles to (see the module docstring)."""
    if not action.cond:
        yield set(action.pre), set(action.neg), set(action.add), set(action.delete)
        return
    choices = []
    for ce in action.cond:
        lits = [(a, True) for a in ce.pos] + [(a, False) for a in ce.neg]
        branches = [("fire", tuple(lits))]
        for j, (atom, positive) in enumerate(lits):
            branches.append(("skip", tuple(lits[:j]) + ((atom, not positive),)))
        choices.append(branches)
    total = 1
    for c in choices:
        total *= len(c)
    if total > MAX_VARIANTS_PER_ACTION:
        raise PlanningError(
            f"conditional effects of action {action.name} expand into {total} STRIPS actions "
            f"(limit {MAX_VARIANTS_PER_ACTION}); simplify the action"
        )
    for combo in itertools.product(*choices):
        pos, neg = set(action.pre), set(action.neg)
        add, delete = set(action.add), set(action.delete)
        for ce, (kind, lits) in zip(action.cond, combo):
            for atom, positive in lits:
                (pos if positive else neg).add(atom)
            if kind == "fire":
                add.update(ce.add)
                delete.update(ce.delete)
        if pos & neg:
            continue
        yield pos, neg, add, delete


def compile_strips(task: GroundTask) -> StripsTask:
    """Compile negative literals and conditional effects away (see the module docstring)."""
    atoms = list(task.atoms)
    # (origin, pre, neg, add, delete) of every unconditional action, before the complement atoms
    variants: list[tuple[int, tuple, tuple, tuple, tuple]] = []
    negated: set[int] = set(task.goal_neg)
    for idx, action in enumerate(task.actions):
        if not action.cond:
            add = action.add
            delete = action.delete
            if delete and add:
                add_set = set(add)
                delete = tuple(d for d in delete if d not in add_set)
            variants.append((idx, action.pre, action.neg, add, delete))
            negated.update(action.neg)
            continue
        for pos, neg, add, delete in _variants(action):
            delete -= add
            variants.append((idx, tuple(sorted(pos)), tuple(sorted(neg)), tuple(sorted(add)),
                             tuple(sorted(delete))))
            negated.update(neg)
    complement: dict[int, int] = {}
    for atom in sorted(negated):
        complement[atom] = len(atoms)
        atoms.append(f"(not {atoms[atom]})")
    actions = []
    origin = []
    for idx, pre, neg, add, delete in variants:
        if complement:
            if neg:
                pre = pre + tuple(complement[a] for a in neg)
            extra_del = tuple(complement[a] for a in add if a in complement)
            extra_add = tuple(complement[a] for a in delete if a in complement)
            if extra_add:
                add = add + extra_add
            if extra_del:
                delete = delete + extra_del
        actions.append((f"a{len(actions)}", pre, add, delete))
        origin.append(idx)
    init = set(task.init)
    init.update(c for a, c in complement.items() if a not in task.init)
    goal = set(task.goal_pos)
    goal.update(complement[a] for a in task.goal_neg)
    if not init or any(not a[1] for a in actions):
        true_atom = len(atoms)
        atoms.append(TRUE_ATOM)
        init.add(true_atom)
        actions = [(n, pre if pre else (true_atom,), add, delete) for n, pre, add, delete in actions]
    return StripsTask(atoms, actions, origin, sorted(init), sorted(goal))
