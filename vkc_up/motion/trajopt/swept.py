"""Adaptive sub-sampling of one trajectory segment for the swept collision term.

Along a segment a pair's distance changes by at most its displacement bound per unit of the
segment's parameter, so :func:`refine_segment` samples a segment only where that bound leaves room
for the pair to come closer than its threshold, bisecting until the interval is shorter than the
pair's sample spacing or the options' ``max_substeps`` are spent.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from vkc_up.motion.trajopt.collision import CollisionTerm, PairKey


def refine_segment(term: "CollisionTerm", t: int, X: np.ndarray, w: np.ndarray, step_pairs, reach,
                   states: list, put) -> None:
    """Sub-sample segment t -> t + 1 of trajectory ``X`` (joint motion ``w``) where a pair of
    ``term`` may come closer than its threshold, appending the sampled states and ``put``-ting their
    rows (:meth:`CollisionTerm.swept_pairs`: ``step_pairs`` and ``reach`` are the pairs found at
    each state and the distance they were queried to)."""
    o = term.opts
    pmask = term.pair_mask
    # clearance (sd - threshold) of each close pair at both ends; a pair not found at an
    # end is at least that end's query distance away
    ends: dict[PairKey, list] = {}
    for side, lst in enumerate((step_pairs[t], step_pairs[t + 1])):
        for val, p in lst:
            e = ends.setdefault(p.key, [None, None, p])
            e[side] = -val
    # (pair, alpha0, alpha1, clearance0, clearance1, displacement bound, threshold)
    todo = []
    for key, (c0, c1, p) in ends.items():
        thr = term.threshold_of(p)
        c0 = c0 if c0 is not None else reach[t] - thr
        c1 = c1 if c1 is not None else reach[t + 1] - thr
        todo.append((p, 0.0, 1.0, c0, c1, float(pmask[key] @ w), thr))
    # adaptive bisection: along the segment a pair's distance changes by at most Dp per
    # unit of alpha, so on [a0, a1] it stays >= (c0 + c1 - Dp (a1 - a0)) / 2 above its
    # threshold; an interval is split (sampled at its midpoint) only while that bound is
    # negative and the interval is longer than the pair's sample spacing
    budget = o.max_substeps
    sampled: dict[float, int] = {}
    while todo and budget > 0:
        need: dict[float, list] = {}
        nxt = []
        for item in todo:
            p, a0, a1, c0, c1, Dp, thr = item
            D = Dp * (a1 - a0)
            if (c0 + c1 - D) / 2 >= 0.0 or D <= term.resolution_for(thr):
                continue
            need.setdefault(0.5 * (a0 + a1), []).append(item)
        for a in sorted(need):
            if a not in sampled:
                if budget <= 0:
                    break
                budget -= 1
                states.append((1 - a) * X[t] + a * X[t + 1])
                sampled[a] = len(states) - 1
            si = sampled[a]
            items = need[a]
            found = {pp.key: (v, pp) for v, pp in
                     term.pairs_at(states[si], o.active_distance, [it[0].key for it in items])}
            for p, a0, a1, c0, c1, Dp, thr in items:
                hit = found.get(p.key)
                if hit is not None:
                    put(t, hit[0], si, a, hit[1])
                    cm = -hit[0]
                else:
                    cm = o.active_distance - thr
                nxt.append((p, a0, a, c0, cm, Dp, thr))
                nxt.append((p, a, a1, cm, c1, Dp, thr))
        todo = nxt
