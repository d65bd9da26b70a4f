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
    goal_set = frozenset(goal)
    root = frozenset(init)
    root_g = len(goal_set - root)
    if root_g == 0:
        return SearchResult([], 1, 0)
    succ = _Successors(actions)
    relaxed = sorted(relaxed_plan_atoms(actions, init, goal) - root)
    bit = {a: 1 << k for k, a in enumerate(relaxed)}
    adds = [tuple(a) for _, _, a, _ in actions]
    dels = [frozenset(d) for _, _, _, d in actions]
    goal_adds = [tuple(x for x in a if x in goal_set) for a in adds]
    goal_dels = [tuple(x for x in d if x in goal_set) for d in dels]
    r_adds = [sum(bit.get(x, 0) for x in a) for a in adds]

    tables: dict[tuple[int, int], set[int]] = {(root_g, 0): set(root)}
    # node i: (parent node, action); a node not yet expanded keeps its parent's state and its #r bit set
    parents: list[tuple[int, int]] = [(-1, -1)]
    states: dict[int, tuple[frozenset, int]] = {0: (root, 0)}
    open_list: list[tuple[int, int, int]] = [(root_g, 0, 0)]
    generated, expanded = 1, 0
    while open_list:
        g, node, r = heapq.heappop(open_list)
        state, achieved = states.pop(node)
        if node:  # made from the parent's state here, when expanded, not when generated
            a = parents[node][1]
            dele = dels[a]
            state = (state - dele).union(adds[a]) if dele else state.union(adds[a])
        expanded += 1
        if check is not None and not expanded % CHECK_EVERY:
            check()
        table = tables[g, r]
        for a in succ.applicable(state):
            if generated >= max_generated:
                return SearchResult(None, generated, expanded, False, {"partitions": len(tables)})
            add = adds[a]
            child_g = g
            for x in goal_adds[a]:
                if x not in state:
                    child_g -= 1
            for x in goal_dels[a]:
                if x in state and x not in add:
                    child_g += 1
            child_achieved = achieved | r_adds[a]
            child_r = child_achieved.bit_count() if child_achieved != achieved else r
            generated += 1
            dele = dels[a]
            if child_g == g and child_r == r:  # the parent's atoms are all in this table already
                novel = [x for x in add if x not in table]
                if not novel:
                    continue
                table.update(novel)
            else:
                other = tables.get((child_g, child_r))
                if other is None:
                    tables[child_g, child_r] = set(state - dele).union(add)
                else:
                    missing = state.difference(other)
                    if missing and dele:
                        missing = missing.difference(dele)
                    novel = [x for x in add if x not in other]
                    if not missing and not novel:
                        continue
                    other.update(missing)
                    other.update(novel)
            parents.append((node, a))
            if child_g == 0:
                return SearchResult(_plan(parents, len(parents) - 1), generated, expanded,
                                    stats={"partitions": len(tables)})
            states[len(parents) - 1] = (state, child_achieved)
            heapq.heappush(open_list, (child_g, len(parents) - 1, child_r))
    return SearchResult(None, generated, expanded, True, {"partitions": len(tables)})


def _plan(parents: list[tuple[int, int]], node: int) -> list[int]:
    steps = []
    while node > 0:
        node, action = parents[node]
        steps.append(action)
    steps.reverse()
    return steps
