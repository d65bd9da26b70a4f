"""Which links of one kinematic tree never need a collision check, from the tree's joints alone.

Two rules, shared by the motion layer's allowed-collision matrix (links as PyBullet indices) and the
robot description's list of disabled pairs (links as names), so that both always agree:

* ``rigid``: links joined by fixed joints only (one rigid group) never move relative to each other;
* ``adjacent``: across a movable joint, every link of the child's rigid group against every link of
  the parent's rigid group (the joint's housing overlaps its neighbours).

Links are any hashable ids; a tree is given as ``{child: (parent, fixed)}``, one entry per joint.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from typing import TypeVar

L = TypeVar("L", bound=Hashable)

#: Reasons of the two rules, as the allowed-collision matrix and ``vkc-up robot check`` name them.
RIGID = "rigid"
ADJACENT = "adjacent"


def rigid_groups(joints: Mapping[L, tuple[L, bool]], links: Iterable[L] = ()) -> dict[L, frozenset[L]]:
    """``{link: its rigid group}`` for every link of the joints (and of ``links``, a link without joints
    being its own group).

    Args:
        joints: ``{child: (parent, fixed)}``, one entry per joint; any order.
        links: links to include even if no joint names them (a body's lone root).
    """
    adj: dict[L, list[L]] = {}
    for child, (parent, fixed) in joints.items():
        adj.setdefault(child, [])
        adj.setdefault(parent, [])
        if fixed:
            adj[child].append(parent)
            adj[parent].append(child)
    for link in links:
        adj.setdefault(link, [])
    out: dict[L, frozenset[L]] = {}
    for start in adj:
        if start in out:
            continue
        seen, todo = {start}, [start]
        while todo:
            for m in adj[todo.pop()]:
                if m not in seen:
                    seen.add(m)
                    todo.append(m)
        grp = frozenset(seen)
        for n in grp:
            out[n] = grp
    return out


def kinematic_pairs(joints: Mapping[L, tuple[L, bool]], links: Iterable[L]) -> list[tuple[L, L, str]]:
    """The ``rigid`` then the ``adjacent`` pairs among ``links``, each ``(a, b, reason)`` once.

    Args:
        joints: ``{child: (parent, fixed)}`` of the whole tree: rigid groups run through every link,
            also those left out of ``links``.
        links: the links pairs are made of (e.g. only those with collision geometry), in the order the
            pairs list them.
    """
    links = list(links)
    group = rigid_groups(joints, links)
    members: dict[frozenset[L], list[L]] = {}
    for n in links:
        members.setdefault(group[n], []).append(n)
    out = []
    for grp in members.values():
        for i, a in enumerate(grp):
            out.extend((a, b, RIGID) for b in grp[i + 1:])
    for child, (parent, fixed) in joints.items():
        if fixed:
            continue
        for a in members.get(group[parent], []):
            out.extend((a, b, ADJACENT) for b in members.get(group[child], []))
    return out
