"""Collision avoidance as a linearised, swept signed-distance constraint (TrajOpt's collision term).

For every pair (a, b) that may collide — a link of the moving VKC body against a link of any other
body, or two links of the VKC body if it checks self-collision, minus the pairs the world's
:class:`~vkc_up.motion.acm.AllowedCollisions` disables — the constraint is

.. math::  margin_{ab} - sd_{ab}(q) \\le 0,

``margin_ab`` the safety margin (or the pair's tolerated start penetration if that is lower).
PyBullet's ``getClosestPoints`` gives, for pairs closer than ``active_distance``, the witness points
p_a, p_b, the normal n (on b, pointing to a) and sd; the linearisation is

.. math::  sd(q + δq) ≈ sd(q) + nᵀ (J_a(p_a) - J_b(p_b)) δq,

with J the point Jacobians (J_b = 0 for static bodies).

**Swept check (between steps).** PyBullet has no convex-hull cast for multibodies, so motion between
steps t and t+1 is checked at sub-states ``q(α) = (1-α) q_t + α q_{t+1}``, whose constraint rows get
the Jacobian ``(1-α) ∂/∂q_t + α ∂/∂q_{t+1}``. The number of sub-states is chosen from the world's
workspace displacement bound ``D = Σ_j |Δq_j| lever_j`` (:meth:`World.motion_steps`): no point of any
link moves more than ``swept_resolution`` between two checked states. Because a signed distance is
1-Lipschitz in the displacement of the links, a segment whose two ends have no pair within
``active_distance`` and with ``D/2 < active_distance - margin`` cannot come closer than ``margin``
anywhere in between, and is not sub-sampled; every other segment is. Between two checked sub-states
the distance can drop by at most ``swept_resolution / 2``, so a margin of at least half the
resolution keeps the dense re-check (at 1 cm) free of penetration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pybullet as pb
import scipy.sparse as sp

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt.bullet_model import BulletModel
from vkc_up.motion.trajopt.problem import ConstraintTerm, Linearization

if TYPE_CHECKING:  # pragma: no cover
    pass

__all__ = ["CollisionOptions", "CollisionTerm", "PairDistance", "PairQuery", "closest_pairs"]


@dataclass
class CollisionOptions:
    """Options of the collision term.

    Attributes:
        margin: safety margin (m): every pair must keep sd >= margin. The authors use 1e-4 with
            TrajOpt's exact swept hulls; our sampled sweep needs margin >= swept_resolution / 2 for the
            guarantee above, hence 0.02 with a 0.04 resolution.
        active_distance: pairs closer than this are linearised (margin + TrajOpt's "buffer").
        swept_resolution: maximal workspace displacement (m) between two checked sub-states.
        max_substeps: cap on sub-states per segment (the resolution is coarsened beyond it).
        coeff: ℓ1 penalty multiplier (authors 10).
    """

    margin: float = 0.02
    active_distance: float = 0.1
    swept_resolution: float = 0.04
    max_substeps: int = 40
    coeff: float = 10.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.margin) and self.margin >= 0):
            raise MotionError(f"CollisionOptions: margin must be >= 0, got {self.margin!r}")
        if not self.active_distance > self.margin:
            raise MotionError(f"CollisionOptions: active_distance {self.active_distance} must exceed "
                              f"margin {self.margin}")
        if not self.swept_resolution > 0 or self.max_substeps < 1:
            raise MotionError("CollisionOptions: swept_resolution must be > 0 and max_substeps >= 1")


@dataclass
class PairDistance:
    """One close pair at one state: link indices, witness points, normal (on b towards a), distance."""

    link_a: int
    body_b: int          # PyBullet uid of body b
    link_b: int
    point_a: np.ndarray
    point_b: np.ndarray
    normal: np.ndarray
    distance: float
    threshold: float     # required minimum distance for this pair
    label: str


class PairQuery:
    """Close pairs of the model's body against every other body (and itself), ACM-filtered.

    Candidate pairs are fixed when the query is built: each collision link of the VKC body that the
    planned joints move, against each collision link of the other bodies, and against the body's own
    links that move relative to it (pairs whose relative pose the planned joints cannot change have
    a constant distance and are left out); pairs the world's ACM disables are dropped. At a state, a
    numpy AABB test (boxes grown by the query distance) selects the pairs that reach
    ``getClosestPoints``, called per link pair: far cheaper than PyBullet's whole-body query on a
    20-link robot.

    Args:
        model: the VKC body model.
    """

    def __init__(self, model: BulletModel) -> None:
        self.model = model
        world, body = model.world, model.body
        cid = world.cid
        self.cid = cid
        acm = world.acm

        def has_shape(uid, link):
            return bool(pb.getCollisionShapeData(uid, link, physicsClientId=cid))

        links = [i for i in sorted(body.link_refs) if has_shape(body.uid, i)]
        planned = set(model.joint_names)
        jname = {j: n for n, j in body.joints.items()}

        def movers(idx):
            out, i = set(), idx
            while i >= 0:
                if jname.get(i) in planned:
                    out.add(jname[i])
                i = body.parent[i]
            return frozenset(out)

        mv = {i: movers(i) for i in links}
        self.moving = [i for i in links if mv[i]]
        # self pairs: the planned joints change their relative pose (different mover sets)
        self_pairs = []
        if body.self_collision:
            for a_i, a in enumerate(links):
                for b in links[a_i + 1:]:
                    if mv[a] == mv[b] or not (mv[a] or mv[b]):
                        continue
                    if acm.is_disabled(body.link_refs[a], body.link_refs[b]):
                        continue
                    self_pairs.append((a, b))
        self.self_pairs = np.array(self_pairs, dtype=int).reshape(-1, 2)
        # other bodies: static during the plan, AABBs cached
        ext = []
        for other in world.bodies.values():
            if other is body:
                continue
            for lb in sorted(other.link_refs):
                if not has_shape(other.uid, lb):
                    continue
                lo, hi = pb.getAABB(other.uid, lb, physicsClientId=cid)
                ext.append((other, lb, np.asarray(lo), np.asarray(hi)))
        self.ext = ext
        self.ext_lo = np.array([e[2] for e in ext]).reshape(-1, 3)
        self.ext_hi = np.array([e[3] for e in ext]).reshape(-1, 3)
        # moving link x external link candidates, ACM-filtered
        pairs = []
        for a in self.moving:
            for k, (other, lb, _, _) in enumerate(ext):
                if not acm.is_disabled(body.link_refs[a], other.link_refs[lb]):
                    pairs.append((a, k))
        self.ext_pairs = np.array(pairs, dtype=int).reshape(-1, 2)
        self.links = links
        self._by_uid = {b.uid: b for b in world.bodies.values()}

    def query(self, max_distance: float, margin: float) -> list[PairDistance]:
        """Pairs closer than ``max_distance`` at the body's current state."""
        model = self.model
        body = model.body
        world = model.world
        acm = world.acm
        cid = self.cid
        uid = body.uid
        aabb = {}
        for i in self.links:
            lo, hi = pb.getAABB(uid, i, physicsClientId=cid)
            aabb[i] = (np.asarray(lo), np.asarray(hi))
        out: list[PairDistance] = []
        d = max_distance
        if len(self.ext_pairs):
            alo = np.array([aabb[a][0] for a in self.ext_pairs[:, 0]])
            ahi = np.array([aabb[a][1] for a in self.ext_pairs[:, 0]])
            blo = self.ext_lo[self.ext_pairs[:, 1]]
            bhi = self.ext_hi[self.ext_pairs[:, 1]]
            hit = np.all((alo - d <= bhi) & (blo - d <= ahi), axis=1)
            for a, k in self.ext_pairs[hit]:
                other, lb = self.ext[k][0], self.ext[k][1]
                for cp in pb.getClosestPoints(uid, other.uid, d, int(a), int(lb), physicsClientId=cid):
                    ra, rb = body.link_refs[cp[3]], other.link_refs[cp[4]]
                    out.append(PairDistance(int(a), other.uid, int(lb), np.asarray(cp[5]), np.asarray(cp[6]),
                                            np.asarray(cp[7]), float(cp[8]), float(acm.threshold(ra, rb, margin)),
                                            f"{ra}<->{rb}"))
        if len(self.self_pairs):
            alo = np.array([aabb[a][0] for a in self.self_pairs[:, 0]])
            ahi = np.array([aabb[a][1] for a in self.self_pairs[:, 0]])
            blo = np.array([aabb[b][0] for b in self.self_pairs[:, 1]])
            bhi = np.array([aabb[b][1] for b in self.self_pairs[:, 1]])
            hit = np.all((alo - d <= bhi) & (blo - d <= ahi), axis=1)
            for a, b in self.self_pairs[hit]:
                for cp in pb.getClosestPoints(uid, uid, d, int(a), int(b), physicsClientId=cid):
                    ra, rb = body.link_refs[cp[3]], body.link_refs[cp[4]]
                    out.append(PairDistance(int(a), uid, int(b), np.asarray(cp[5]), np.asarray(cp[6]),
                                            np.asarray(cp[7]), float(cp[8]), float(acm.threshold(ra, rb, margin)),
                                            f"{ra}<->{rb}"))
        return out


    def query_pairs(self, keys, max_distance: float, margin: float) -> list[PairDistance]:
        """Only the given pairs ``(link_a, uid_b, link_b)`` closer than ``max_distance``."""
        model = self.model
        body = model.body
        acm = model.world.acm
        by_uid = self._by_uid
        out = []
        for a, ub, lb in keys:
            other = by_uid[ub]
            for cp in pb.getClosestPoints(body.uid, ub, max_distance, a, lb, physicsClientId=self.cid):
                ra, rb = body.link_refs[cp[3]], other.link_refs[cp[4]]
                out.append(PairDistance(a, ub, lb, np.asarray(cp[5]), np.asarray(cp[6]), np.asarray(cp[7]),
                                        float(cp[8]), float(acm.threshold(ra, rb, margin)), f"{ra}<->{rb}"))
        return out


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def closest_pairs(model: BulletModel, max_distance: float, margin: float) -> list[PairDistance]:
    """Close pairs of the model's body at its current state, ACM-filtered (see :class:`PairQuery`)."""
    return PairQuery(model).query(max_distance, margin)


class CollisionTerm(ConstraintTerm):
    """Swept signed-distance constraint over the whole trajectory (rows ``threshold - sd <= 0``).

    Args:
        model: the VKC body model (its world supplies the other bodies and the ACM).
        options: :class:`CollisionOptions`.
        name: term name.
    """

    kind = "ineq"

    def __init__(self, model: BulletModel, options: CollisionOptions | None = None,
                 name: str = "collision") -> None:
        self.model = model
        self.opts = options or CollisionOptions()
        self.coeff = self.opts.coeff
        self.name = name
        self.kind = "ineq"
        #: pair label -> lowered threshold (pairs already closer than the margin at q_1)
        self.relax: dict[str, float] = {}
        self._query: PairQuery | None = None
        self._cache = None
        self._levers: np.ndarray | None = None

    def _displacement(self, qa: np.ndarray, qb: np.ndarray) -> float:
        """Upper bound on how far any point of the body moves along the segment qa -> qb (m)."""
        m = self.model
        if self._levers is None:
            self._levers = np.array([m.body.lever[n] for n in m.joint_names])
        return float(np.sum(np.abs(qb - qa) * self._levers))

    def _pairs_at(self, q: np.ndarray, max_distance: float | None = None,
                  keys=None) -> list[tuple[float, PairDistance]]:
        """(threshold - sd, pair) per close pair at state q (the closest point of each pair).

        Args:
            q: the state.
            max_distance: query distance (default ``active_distance``).
            keys: only these pairs ``(link_a, uid_b, link_b)`` (default: all candidates).
        """
        m = self.model
        m.set(q)
        if self._query is None:
            self._query = PairQuery(m)
        d = self.opts.active_distance if max_distance is None else max_distance
        if keys is None:
            found = self._query.query(d, self.opts.margin)
        else:
            found = self._query.query_pairs(keys, d, self.opts.margin)
        best: dict[str, tuple[float, PairDistance]] = {}
        relax = self.relax
        for p in found:
            thr = p.threshold if p.label not in relax else min(p.threshold, relax[p.label])
            val = thr - p.distance
            if p.label not in best or val > best[p.label][0]:
                best[p.label] = (val, p)
        return list(best.values())

    def _gradient(self, q: np.ndarray, p: PairDistance, cache: dict) -> np.ndarray:
        """d(threshold - sd)/dq at state q (the body must be at q)."""
        m = self.model

        def jac(link, point):
            J0 = cache.get(link)
            if J0 is None:
                J0 = cache[link] = m.link_origin_jacobian(link)
            o, J = J0
            return J[:3] - _skew(point - o) @ J[3:]

        g = p.normal @ jac(p.link_a, p.point_a)
        if p.body_b == m.uid:
            g = g - p.normal @ jac(p.link_b, p.point_b)
        return -g

    def _collect(self, X: np.ndarray):
        """Rows (segment, pair) -> worst sample over the segment; cached for the trajectory X.

        Each step state is queried out to ``max(active_distance, D/2 + margin)``, D the displacement
        bound of its adjacent segments, so every pair not found there keeps ``sd > D/2 + margin``
        and cannot reach its threshold within the segment (1-Lipschitz). Only the pairs found with
        ``sd - threshold <= D/2`` at an end are re-queried at the segment's sub-states, spaced so that
        no point moves more than ``swept_resolution`` between samples.
        """
        key = X.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        o = self.opts
        T = X.shape[0]
        D = [self._displacement(X[t], X[t + 1]) for t in range(T - 1)]
        step_pairs = []
        for t in range(T):
            near = max(D[t - 1] if t > 0 else 0.0, D[t] if t < T - 1 else 0.0)
            step_pairs.append(self._pairs_at(X[t], max(o.active_distance, near / 2 + o.margin + 1e-6)))
        rows: dict[tuple[int, str], tuple[float, int, float, PairDistance]] = {}
        states: list[np.ndarray] = [X[t] for t in range(T)]
        floor = o.margin - o.active_distance  # rows below this value are inactive

        def put(seg, val, si, alpha, p):
            if val < floor:
                return
            k = (seg, p.label)
            old = rows.get(k)
            if old is None or val > old[0]:
                rows[k] = (val, si, alpha, p)

        for t in range(T):
            for val, p in step_pairs[t]:
                if t < T - 1:
                    put(t, val, t, 0.0, p)
                if t > 0:
                    put(t - 1, val, t, 1.0, p)
        for t in range(T - 1):
            if D[t] <= o.swept_resolution:
                continue
            risky = {}
            for val, p in step_pairs[t] + step_pairs[t + 1]:
                if -val <= D[t] / 2:  # clearance within reach of the motion
                    risky[(p.link_a, p.body_b, p.link_b)] = True
            if not risky:
                continue
            k = min(int(math.ceil(D[t] / o.swept_resolution)), o.max_substeps)
            for j in range(1, k):
                a = j / k
                q = (1 - a) * X[t] + a * X[t + 1]
                states.append(q)
                si = len(states) - 1
                for val, p in self._pairs_at(q, o.active_distance, list(risky)):
                    put(t, val, si, a, p)
        out = (rows, states)
        self._cache = (key, out)
        return out

    def linearize(self, X: np.ndarray) -> Linearization:
        T, n = X.shape
        rows, states = self._collect(X)
        by_state: dict[int, list] = {}
        for key, (val, si, a, p) in rows.items():
            by_state.setdefault(si, []).append((key, val, a, p))
        vals, labels, data, ri, ci = [], [], [], [], []
        r = 0
        for si in sorted(by_state):
            q = states[si]
            self.model.set(q)
            cache: dict = {}
            for (seg, lab), val, a, p in by_state[si]:
                g = self._gradient(q, p, cache)
                vals.append(val)
                labels.append(f"{self.name}[segment {seg}, alpha {a:.2f}] {lab}")
                if a == 0.0:
                    data.append(g)
                    ci.append(np.arange(n) + seg * n)
                    ri.append(np.full(n, r))
                elif a == 1.0:
                    data.append(g)
                    ci.append(np.arange(n) + (seg + 1) * n)
                    ri.append(np.full(n, r))
                else:
                    data.append(np.concatenate([(1 - a) * g, a * g]))
                    ci.append(np.arange(2 * n) + seg * n)
                    ri.append(np.full(2 * n, r))
                r += 1
        if data:
            jac = sp.csr_matrix((np.concatenate(data), (np.concatenate(ri), np.concatenate(ci))),
                                shape=(r, T * n))
        else:
            jac = sp.csr_matrix((0, T * n))
        return Linearization(np.asarray(vals, dtype=float), jac, tuple(labels))

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        rows, _ = self._collect(X)
        return np.array([v[0] for v in rows.values()], dtype=float)

    def state_clearance(self, q: np.ndarray) -> float:
        """Smallest ``sd - threshold`` over close pairs at state q (``+inf`` if none is close)."""
        return -max((v for v, _ in self._pairs_at(np.asarray(q, float))), default=-math.inf)

    def state_residual(self, q: np.ndarray, extra: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """Hinge rows ``max(threshold + extra - sd, 0)`` and their Jacobian at state q (for IK)."""
        q = np.asarray(q, float)
        pairs = [(v + extra, p) for v, p in self._pairs_at(q) if v + extra > 0]
        cache: dict = {}
        n = len(self.model.joint_names)
        if not pairs:
            return np.zeros(0), np.zeros((0, n))
        self.model.set(q)
        J = np.array([self._gradient(q, p, cache) for _, p in pairs])
        return np.array([v for v, _ in pairs]), J

    def _rows_at(self, q: np.ndarray, want_jac: bool):
        """(value, gradient or None, label) per close pair at state q (for tests and diagnosis)."""
        pairs = self._pairs_at(np.asarray(q, float))
        cache: dict = {}
        return [(v, self._gradient(q, p, cache) if want_jac else None, p.label) for v, p in pairs]
