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
  becomes the precondition of every action that had none;
- padding atoms ``(vkc-up-pad-<i>)``, never true and in no action, may follow, so that LAPKT's per-action
  atom sets avoid a size that makes its set-up three fifths slower (see :func:`lapkt_padding`); they
  change no state, no novelty and no node count.

Nothing here imports LAPKT: :meth:`StripsTask.to_lapkt` gives the plain lists sent to the worker.

:class:`StripsStream` does the same compilation one ground action at a time, for tasks without
conditional effects, so that the grounder can hand actions to the LAPKT worker while it is still
grounding (the worker loads them into LAPKT on the other core); its result is identical to
:func:`compile_strips` on the finished ground task.
"""

from __future__ import annotations

import itertools
from array import array
from dataclasses import dataclass, field
from typing import Callable

from vkc_up.errors import PlanningError

MAX_VARIANTS_PER_ACTION = 4096
TRUE_ATOM = "(vkc-up-true)"
PAD_ATOM = "(vkc-up-pad-{})"


PAD_MIN_ACTIONS = 2048


def lapkt_padding(n_atoms: int, n_actions: int) -> int:
    """How many never-true atoms to append to a task of ``n_atoms`` atoms for LAPKT's sake.

    LAPKT keeps four bit sets of |F| bits per action (32-bit words), allocated one after the other for
    every action, and its ``BFWS::solve`` starts with ``compute_edeletes``: for every atom, a test of
    one word of every action's delete set. When those sets' malloc chunks (glibc: 4 * words + 8 bytes,
    rounded up to 16) are a multiple of 64 bytes, the words tested together lie a multiple of four cache
    lines apart and fall into a quarter of the L2 cache's sets, which slows that set-up by about half on
    the largest tasks (every word count with ``words % 16`` in 11..14 is slow, every other one fast).
    Appending at most 128 atoms moves the word count to the next fast size. The padding atoms are never
    true and in no action, so they change neither the states nor their novelty (LAPKT's node counts are
    the same with and without). Below :data:`PAD_MIN_ACTIONS` actions the sets fit the cache either way
    and nothing is padded.
    """
    if n_actions < PAD_MIN_ACTIONS:
        return 0
    words = -(-n_atoms // 32)
    if words % 16 not in (11, 12, 13, 14):
        return 0
    good = words + 15 - words % 16
    return 32 * (good - 1) + 1 - n_atoms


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
    """Compile negative literals and conditional effects away (see the module docstring).

    Conditional effects are expanded into unconditional variants first (that also tells which atoms
    are used negatively); the variants then go through :class:`StripsStream`, the one place where
    complement atoms, the always-true atom and the padding are made.
    """
    # (origin, pre, neg, add, delete) of every unconditional action, before the complement atoms
    variants: list[tuple[int, tuple, tuple, tuple, tuple]] = []
    negated: set[int] = set(task.goal_neg)
    for idx, action in enumerate(task.actions):
        if not action.cond:
            variants.append((idx, action.pre, action.neg, action.add, action.delete))
            negated.update(action.neg)
            continue
        for pos, neg, add, delete in _variants(action):
            delete -= add
            variants.append((idx, tuple(sorted(pos)), tuple(sorted(neg)), tuple(sorted(add)),
                             tuple(sorted(delete))))
            negated.update(neg)
    stream = StripsStream()
    stream.begin(list(task.atoms), task.init, task.goal_pos, task.goal_neg, negated,
                 needs_true=any(not pre and not neg for _, pre, neg, _, _ in variants),
                 n_actions=len(variants))
    for idx, pre, neg, add, delete in variants:
        stream.add_parts(idx, pre, neg, add, delete)
    return stream.finish()


def encode_actions(actions) -> array:
    """Flatten STRIPS actions ``(name, pre, add, delete)`` into the worker's wire format: per action
    ``len(pre), *pre, len(add), *add, len(delete), *delete`` as 32-bit integers (names are implied:
    action ``i`` is ``a<i>``)."""
    flat = array("i")
    for _, pre, add, delete in actions:
        flat.append(len(pre))
        flat.extend(pre)
        flat.append(len(add))
        flat.extend(add)
        flat.append(len(delete))
        flat.extend(delete)
    return flat


class StripsStream:
    """:func:`compile_strips`, one ground action at a time, for tasks without conditional effects.

    The grounder calls :meth:`begin` once the atoms, the initial state, the goal and the set of atoms
    used negatively are known (before any action is built), then :meth:`add` for every ground action in
    order; :meth:`finish` returns the :class:`StripsTask`, identical to ``compile_strips`` of the
    finished ground task. Along the way ``emit`` receives the worker messages: ``{"cmd": "atoms",
    "atoms": names}`` first, then ``{"cmd": "actions", "flat": array}`` every ``chunk_size`` actions
    (see :func:`encode_actions`). LAPKT needs every atom before the first action (``add_effect``
    reads a table sized by the atom count), so the grounder also tells :meth:`begin` whether the
    always-true atom will be needed (an action without preconditions, or an empty initial state).

    Args:
        emit: called with each message (None: compile only).
        chunk_size: actions per ``actions`` message. Default 64: small, because the last chunk is
            the worker's loading still left when grounding ends.
        check: called every ``chunk_size`` actions when compiling only (a deadline's check, which
            ``emit`` makes itself otherwise); it may raise to stop the grounding.
    """

    def __init__(self, emit: Callable[[dict], None] | None = None, chunk_size: int = 64,
                 check: Callable[[], None] | None = None) -> None:
        self.emit = emit
        self.check = check
        self.chunk_size = chunk_size
        self.started = False
        self.atoms: list[str] = []
        self._raw: list[tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]] = []
        self.origin: list[int] = []
        self._sent = 0
        self._flat: list[int] = []  # the wire form of the actions not yet emitted

    def begin(self, atoms: list[str], init, goal_pos, goal_neg, negated, needs_true: bool,
              n_actions: int = 0) -> None:
        """Start the task: ``negated`` must be every atom some ground action's precondition or the goal
        uses negatively (the complement atoms ``(not p)`` follow the atoms, in sorted order), and
        ``needs_true`` whether some action will have no precondition at all; ``n_actions`` is how many
        actions (at most) will follow, for :func:`lapkt_padding`."""
        n = len(atoms)
        order = sorted(negated)
        self.complement = {a: n + i for i, a in enumerate(order)}
        self._comp_list: list[int | None] = [None] * n  # atom -> its complement atom, if any
        for a, c in self.complement.items():
            self._comp_list[a] = c
        self.atoms = list(atoms) + [f"(not {atoms[a]})" for a in order]
        self.true_atom = len(self.atoms)
        init_set = set(init)
        init_set.update(c for a, c in self.complement.items() if a not in init_set)
        self.init = init_set
        goal = set(goal_pos)
        goal.update(self.complement[a] for a in goal_neg)
        self.goal = goal
        self.use_true = needs_true or not init_set
        if self.use_true:
            self.atoms.append(TRUE_ATOM)
            self.init.add(self.true_atom)
        self.atoms.extend(PAD_ATOM.format(i) for i in range(lapkt_padding(len(self.atoms), n_actions)))
        self.started = True
        if self.emit is not None:
            self.emit({"cmd": "atoms", "atoms": self.atoms})

    def add(self, origin: int, action: GroundAction, shape: tuple[bool, bool, bool, bool] | None = None) -> None:
        """Compile ground action number ``origin`` (it must have no conditional effects).

        ``shape`` lets a caller that knows the action's schema skip work that cannot apply:
        ``(overlap, negs, add_complemented, delete_complemented)`` -- whether an atom can be both added
        and deleted, whether there are negative preconditions, whether an added / deleted atom can have
        a complement. None (default) checks everything.
        """
        if action.cond:
            raise PlanningError(f"StripsStream cannot compile the conditional effects of {action.name}")
        self.add_parts(origin, action.pre, action.neg, action.add, action.delete, shape)

    def add_parts(self, origin: int, pre, neg, add, delete, shape=None) -> None:
        """:meth:`add` for an unconditional action given by its atom tuples (the grounder's fast path)."""
        overlap, negs, add_comp, del_comp = shape or (True, True, True, True)
        if overlap and delete and add:
            add_set = set(add)
            delete = tuple([d for d in delete if d not in add_set])
        comp = self._comp_list
        if negs and neg:
            pre = (*pre, *map(comp.__getitem__, neg))
        if del_comp:
            extra_add = [c for c in map(comp.__getitem__, delete) if c is not None]
        else:
            extra_add = None
        if add_comp:
            extra_del = [c for c in map(comp.__getitem__, add) if c is not None]
            if extra_del:
                delete = (*delete, *extra_del)
        if extra_add:
            add = (*add, *extra_add)
        if not pre:
            if not self.use_true:
                raise PlanningError("internal: an action has no precondition, but the grounder did not "
                                    "announce one")
            pre = (self.true_atom,)
        self._raw.append((pre, add, delete))
        self.origin.append(origin)
        if self.emit is None:  # compiling only: no wire form to build
            if self.check is not None and len(self._raw) % self.chunk_size == 0:
                self.check()
            return
        flat = self._flat
        flat.append(len(pre))
        flat += pre
        flat.append(len(add))
        flat += add
        flat.append(len(delete))
        flat += delete
        if len(self._raw) - self._sent >= self.chunk_size:
            self.flush()

    def flush(self) -> None:
        """Emit the actions not yet emitted."""
        if self.emit is not None and self._sent < len(self._raw):
            self.emit({"cmd": "actions", "flat": array("i", self._flat)})
        self._flat = []
        self._sent = len(self._raw)

    @property
    def actions(self) -> list[tuple[str, tuple[int, ...], tuple[int, ...], tuple[int, ...]]]:
        """The STRIPS actions so far, ``(name, pre, add, delete)`` as in :class:`StripsTask`."""
        return [(f"a{i}", pre, add, delete) for i, (pre, add, delete) in enumerate(self._raw)]

    def finish(self) -> StripsTask:
        """Emit the last actions and return the compiled task."""
        self.flush()
        return StripsTask(list(self.atoms), self.actions, list(self.origin), sorted(self.init),
                          sorted(self.goal))
