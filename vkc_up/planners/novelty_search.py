"""Greedy best-first width search BFWS(w, #g) with width 1, on a STRIPS task, in this process.

Lipovetzky & Geffner (AAAI 2017) rank states first by their novelty ``w`` and then by the number of
goal atoms they leave unachieved (``#g``); here every state of novelty > 1 is pruned, so the open list
holds novel states only and is ordered by ``#g`` (ties: first generated, first expanded). A state is
*novel* when it makes some atom true for the first time among the states generated with the same
``#g`` (the novelty table of partition ``#g``). Pruning by novelty subsumes duplicate detection: a state
generated before has all its atoms in its partition's table already, so no closed list is kept.

Why a search of our own before LAPKT's stages: LAPKT's ``BFWS::solve`` starts with
``compute_edeletes``, one bit test for every (atom, action) pair, and its novelty tables are sized
by the atom count at set-up; on the rearrangement tasks both atoms and actions grow with m², so that
set-up grows with m⁴ and dominates at m = 128 (about 7 s of a 10 s solve). Here the set-up is one pass
over the actions (a successor index keyed on one precondition per action), the tables are sets filled
as atoms are first seen in each partition, and a generated state costs its action's effects plus, when
its goal count differs from its parent's, one pass over its atoms.

The search is bounded by counts (``max_generated``), never by the clock, so a task and its options
decide the result. It is incomplete (novelty pruning): a stop without a plan says nothing about the
task, and the caller runs the next stage.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

#: Generated-node budget of :func:`search` by default: well beyond what the rearrangements with 256
#: objects need, and a bound on the memory of the states kept for expansion.
MAX_GENERATED = 2_000_000

#: expansions between two calls of :func:`search`'s ``check``
CHECK_EVERY = 256


@dataclass
class SearchResult:
    """What :func:`search` found: ``plan`` (STRIPS action indices) is None when it stopped without one;
    ``exhausted`` is True when the open list ran empty, False when the budget ended the search."""

    plan: list[int] | None
    generated: int = 0
    expanded: int = 0
    exhausted: bool = False
    stats: dict = field(default_factory=dict)


class _Successors:
    """Applicable actions of a state, from a trie over the actions' preconditions (as Fast Downward's
    successor generator): every action's preconditions, most widely shared first, are a path from the
    root, and the action sits at the path's end. A state walks the trie by intersecting its atoms with
    each visited node's children (a set operation), so its cost follows the matching paths, not the
    number of actions. Built in one pass over the actions."""

    def __init__(self, actions) -> None:
        uses: dict[int, int] = {}
        for _, pre, _, _ in actions:
            for a in pre:
                uses[a] = uses.get(a, 0) + 1
        top = max(uses.values(), default=0) + 1
        rank = {a: (top - u) * (len(uses) + 1) + k for k, (a, u) in enumerate(sorted(uses.items()))}
        # a node: [actions ending here, children by atom, the children's atoms as a frozenset]
        self.root: list = [[], {}, frozenset()]
        nodes = [self.root]
        for i, (_, pre, _, _) in enumerate(actions):
            node = self.root
            for a in sorted(set(pre), key=rank.__getitem__):
                child = node[1].get(a)
                if child is None:
                    child = node[1][a] = [[], {}, frozenset()]
                    nodes.append(child)
                node = child
            node[0].append(i)
        for node in nodes:
            node[2] = frozenset(node[1])

    def applicable(self, state: frozenset) -> list[int]:
        out: list[int] = []
        stack = [self.root]
        while stack:
            actions, children, atoms = stack.pop()
            out.extend(actions)
            if atoms:
                for a in atoms.intersection(state):
                    stack.append(children[a])
        out.sort()  # the order of a set's iteration is not the order of the actions
        return out


def relaxed_plan_atoms(actions, init, goal) -> set[int]:
    """The atoms the actions of a relaxed plan from ``init`` add (best supporters by h_max layers,
    plan extracted backwards from the goal): the ``R`` of BFWS's ``#r``. One pass over the actions'
    preconditions, linear in the task's size."""
    needs: dict[int, list[int]] = {}
    missing = []
    for i, (_, pre, _, _) in enumerate(actions):
        missing.append(len(pre))
        for a in pre:
            needs.setdefault(a, []).append(i)
    supporter: dict[int, int] = {a: -1 for a in init}
    layer = list(supporter)
    ready = [i for i, n in enumerate(missing) if n == 0]
    while layer or ready:
        for a in layer:
            for i in needs.get(a, ()):
                missing[i] -= 1
                if missing[i] == 0:
                    ready.append(i)
        layer = []
        for i in ready:
            for a in actions[i][2]:
                if a not in supporter:
                    supporter[a] = i
                    layer.append(a)
        ready = []
    chosen: set[int] = set()
    todo = [a for a in goal if a in supporter]
    seen = set(todo)
    while todo:
        a = todo.pop()
        i = supporter[a]
        if i < 0 or i in chosen:
            continue
        chosen.add(i)
        for p in actions[i][1]:
            if p not in seen:
                seen.add(p)
                todo.append(p)
    return {a for i in chosen for a in actions[i][2]}


def search(actions, init, goal, max_generated: int = MAX_GENERATED, check=None) -> SearchResult:
    """Run BFWS(1, #g) with novelty partitioned by ``(#g, #r)`` on a STRIPS task.

    ``#r`` counts the atoms of :func:`relaxed_plan_atoms` made true on the path to a state (a bit set
    per node), as in BFWS(f5); it tells apart states of equal goal count that made different progress.

    Args:
        actions: ``(name, pre, add, delete)`` per action (atom indices; the add list wins over the
            delete list, as :mod:`vkc_up.planners.strips` compiles them).
        init: atom indices true initially.
        goal: atom indices that must all hold.
        max_generated: stop after generating this many states (a count, so the result depends on the
            task only).
        check: called every :data:`CHECK_EVERY` expansions (the caller's wall-clock cap raises from
            it); None for none.

    Returns:
        A :class:`SearchResult`; ``plan`` lists action indices in order.
    """
    root = frozenset(init)
    if frozenset(goal) <= root:
        return SearchResult([], 1, 0)
    return _Search(actions, root, goal).run(max_generated, check)


class _Search:
    """The tables of one :func:`search`: per action its effects and what they do to ``#g`` and ``#r``;
    per partition ``(#g, #r)`` the atoms seen; per node its parent and action."""

    def __init__(self, actions, root: frozenset, goal) -> None:
        goal_set = frozenset(goal)
        self.succ = _Successors(actions)
        relaxed = sorted(relaxed_plan_atoms(actions, root, goal) - root)
        bit = {a: 1 << k for k, a in enumerate(relaxed)}
        self.adds = [tuple(a) for _, _, a, _ in actions]
        self.dels = [frozenset(d) for _, _, _, d in actions]
        self.goal_adds = [tuple(x for x in a if x in goal_set) for a in self.adds]
        self.goal_dels = [tuple(x for x in d if x in goal_set) for d in self.dels]
        self.r_adds = [sum(bit.get(x, 0) for x in a) for a in self.adds]
        self.root, self.root_g = root, len(goal_set - root)
        self.tables: dict[tuple[int, int], set[int]] = {(self.root_g, 0): set(root)}
        # node i: (parent node, action); a node not yet expanded keeps its parent's state and #r bits
        self.parents: list[tuple[int, int]] = [(-1, -1)]

    def novel_elsewhere(self, state: frozenset, a: int, key: tuple[int, int], missing: dict) -> bool:
        """Whether the child of ``state`` by ``a`` is novel in partition ``key`` (another partition
        than its parent's), recording its atoms there.

        ``missing`` holds, per partition, the parent's atoms not yet in its table, for the siblings
        that follow: one pass over the parent's atoms per partition and expansion, not per child.
        """
        dele, add = self.dels[a], self.adds[a]
        table = self.tables.get(key)
        if table is None:
            self.tables[key] = set(state - dele).union(add)
            missing[key] = state.intersection(dele)
            return True
        left = missing.get(key)
        if left is None:
            left = state.difference(table)
        new_atoms = left.difference(dele) if left and dele else left
        novel = [x for x in add if x not in table]
        if not new_atoms and not novel:
            missing[key] = left
            return False
        table.update(new_atoms)
        table.update(novel)
        missing[key] = left.intersection(dele) if left else left
        return True

    def result(self, plan, generated: int, expanded: int, exhausted: bool = False) -> SearchResult:
        return SearchResult(plan, generated, expanded, exhausted, {"partitions": len(self.tables)})

    def run(self, max_generated: int, check) -> SearchResult:
        adds, dels, goal_adds, goal_dels, r_adds = self.adds, self.dels, self.goal_adds, self.goal_dels, self.r_adds
        tables, parents, applicable = self.tables, self.parents, self.succ.applicable
        states: dict[int, tuple[frozenset, int]] = {0: (self.root, 0)}
        open_list: list[tuple[int, int, int]] = [(self.root_g, 0, 0)]  # (#g, node, #r): FIFO on ties
        generated, expanded = 1, 0
        while open_list:
            g, node, r = heapq.heappop(open_list)
            state, achieved = states.pop(node)
            if node:  # made from the parent's state when expanded, not when generated
                a = parents[node][1]
                state = (state - dels[a]).union(adds[a])
            expanded += 1
            if check is not None and not expanded % CHECK_EVERY:
                check()
            table = tables[g, r]
            missing: dict[tuple[int, int], frozenset] = {}
            for a in applicable(state):
                if generated >= max_generated:
                    return self.result(None, generated, expanded)
                generated += 1
                add = adds[a]
                child_g = g
                if goal_adds[a]:
                    child_g -= sum(1 for x in goal_adds[a] if x not in state)
                if goal_dels[a]:
                    child_g += sum(1 for x in goal_dels[a] if x in state and x not in add)
                child_achieved = achieved | r_adds[a]
                child_r = child_achieved.bit_count() if child_achieved != achieved else r
                if child_g == g and child_r == r:  # the parent's atoms are all in this table already
                    novel = [x for x in add if x not in table]
                    if not novel:
                        continue
                    table.update(novel)
                elif not self.novel_elsewhere(state, a, (child_g, child_r), missing):
                    continue
                parents.append((node, a))
                if child_g == 0:
                    return self.result(_plan(parents, len(parents) - 1), generated, expanded)
                states[len(parents) - 1] = (state, child_achieved)
                heapq.heappush(open_list, (child_g, len(parents) - 1, child_r))
        return self.result(None, generated, expanded, exhausted=True)


def _plan(parents: list[tuple[int, int]], node: int) -> list[int]:
    steps = []
    while node > 0:
        node, action = parents[node]
        steps.append(action)
    steps.reverse()
    return steps
