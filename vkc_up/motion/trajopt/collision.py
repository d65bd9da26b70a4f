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

**Swept check (between steps).** PyBullet has no convex-hull cast for multibodies, so the motion
between steps t and t+1 is checked at sub-states ``q(α) = (1-α) q_t + α q_{t+1}``, whose rows get the
Jacobian ``(1-α) ∂/∂q_t + α ∂/∂q_{t+1}``; per segment and pair only the worst sample is kept as a
row (a sampled version of TrajOpt's one-row-per-pair-per-segment continuous term).

Which samples are needed follows from a displacement bound: along a straight joint-space segment no
point of link a moves more than ``D_a = Σ_{j moves a} |Δq_j| lever_j`` (the world's per-joint lever
bounds), and the distance of a pair changes by at most ``D_ab`` (``D_a`` against a static body; the
joints moving exactly one of the two links for a self pair). A signed distance is 1-Lipschitz in
those displacements: on a stretch of the segment with clearances (sd - threshold) c₀ and c₁ at its
ends and displacement bound D, the pair stays at least ``(c₀ + c₁ - D) / 2`` above its threshold.
Every step state is queried out to ``D/2 + margin`` (D the largest bound of its two segments) so no
pair is missed; the pairs found are then checked by bisection: a stretch whose bound is negative is
sampled at its midpoint (only that pair is re-queried there, states shared between pairs) and both
halves are checked again, until every bound is non-negative or the stretch moves no point more than
the pair's sample spacing (``swept_resolution``, finer for a pair whose threshold is below half of
it), at most ``max_substeps`` sub-states per segment. Between two samples a distance can then drop by
at most half the spacing; a margin of at least that keeps the independent 1 cm dense re-check free
of penetration. Where a pair has room, no sub-state is queried at all (uniform sub-steps at the
spacing queried ~1,700 sub-states per door-opening trajectory).

Links held in place by a closed-chain constraint (an articulated object's base and the parts
rigidly fixed to it) are treated as not moving in these bounds: the chain constraint keeps them
within its tolerance, and the dense re-check verifies the result.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pybullet as pb
import scipy.sparse as sp

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt.bullet_model import BulletModel
from vkc_up.motion.trajopt.problem import ConstraintTerm, Linearization
from vkc_up.motion.trajopt.swept import refine_segment

__all__ = ["CollisionOptions", "CollisionTerm", "PairDistance", "PairQuery", "closest_pairs"]

PairKey = tuple[int, int, int]  # (link of the VKC body, uid of body b, link of body b)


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
    """One close pair at one state: witness points, normal (on b, towards a), distance, threshold."""

    key: PairKey
    point_a: np.ndarray
    point_b: np.ndarray
    normal: np.ndarray
    distance: float
    threshold: float     # required minimum distance for this pair
    label: str           # "owner:link<->owner:link"

    @property
    def link_a(self) -> int:
        return self.key[0]

    @property
    def body_b(self) -> int:
        return self.key[1]

    @property
    def link_b(self) -> int:
        return self.key[2]


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class PairQuery:
    """Close pairs of the model's body against every other body (and itself), ACM-filtered.

    Candidate pairs are fixed when the query is built (the world's bodies and ACM do not change
    during one plan): each collision link of the VKC body that the planned joints move, against each
    collision link of the other bodies, and against the body's own links that move relative to it;
    pairs the ACM disables are dropped. At a state, a numpy AABB test (boxes grown by the query
    distance) selects the pairs that reach ``getClosestPoints``, called per link pair — far cheaper
    than PyBullet's whole-body query on a 20-link robot.

    Args:
        model: the VKC body model.
        margin: the safety margin (thresholds are the margin or the pair's tolerated distance).
        held: link indices held in place by a closed chain (zero displacement bound).
    """

    def __init__(self, model: BulletModel, margin: float, held: Iterable[int] = ()) -> None:
        self.model = model
        world, body = model.world, model.body
        self.cid = world.cid
        self.uid = body.uid
        links = [i for i in sorted(body.link_refs) if self._has_shape(body.uid, i)]
        names = list(model.joint_names)
        planned = set(names)
        jname = {j: n for n, j in body.joints.items()}
        held = set(held)

        def movers(idx):
            out, i = set(), idx
            while i >= 0:
                if jname.get(i) in planned:
                    out.add(jname[i])
                i = body.parent[i]
            return frozenset(out)

        mv = {i: movers(i) for i in links}
        self.mask = {i: np.array([(n in mv[i]) and (i not in held) for n in names], dtype=float)
                     for i in links}
        self.lever = self._levers(links, held, jname, names)
        self.lever_matrix = np.array([self.lever[i] for i in links]).reshape(len(links), len(names))
        self.moving = [i for i in links if mv[i]]
        self.labels: dict[PairKey, str] = {}
        self.thresholds: dict[PairKey, float] = {}
        self.pair_mask: dict[PairKey, np.ndarray] = {}  # pair -> weights: D_ab = weights @ |Δq|
        self.self_pairs = self._self_pairs(links, mv, held, margin)
        self._external_pairs(margin)
        self.links = links
        self._by_uid = {b.uid: b for b in world.bodies.values()}

    def _has_shape(self, uid: int, link: int) -> bool:
        return bool(pb.getCollisionShapeData(uid, link, physicsClientId=self.cid))

    def _levers(self, links: list[int], held: set[int], jname: dict, names: list[str]) -> dict:
        """Per-link levers: a bound on the distance of link i's points from each planned joint's
        axis, config-independent: the link's radius about its frame plus the frame-to-frame
        offsets up to the joint (prismatic joints on the way add their full travel; moving one by
        Δq moves the link by at most |Δq|)."""
        world, body = self.model.world, self.model.body
        planned = set(names)
        pos = {i: np.asarray(world.link_pose(body, i)[0]) for i in body.link_refs}
        radius = {}
        for i in body.link_refs:
            if i in links:
                lo_, hi_ = (np.asarray(v) for v in pb.getAABB(body.uid, i, physicsClientId=self.cid))
                corners = np.array([[x, y, z] for x in (lo_[0], hi_[0]) for y in (lo_[1], hi_[1])
                                    for z in (lo_[2], hi_[2])])
                radius[i] = float(np.max(np.linalg.norm(corners - pos[i], axis=1)))
            else:
                radius[i] = 0.0
        col = {n: k for k, n in enumerate(names)}
        lever = {}
        for i in links:
            lev = np.zeros(len(names))
            if i not in held:
                acc, c = radius[i], i
                while c >= 0:
                    jn = jname.get(c)
                    prism = jn is not None and body.joint_type[jn] == "prismatic"
                    if jn in planned:
                        lev[col[jn]] = 1.0 if prism else acc + 1e-3
                    if prism:
                        lo_l, hi_l = body.limits[jn]
                        acc += max(abs(lo_l), abs(hi_l))
                    par = body.parent[c]
                    if par >= 0 or c in body.parent:
                        acc += float(np.linalg.norm(pos[c] - pos[par]))
                    c = par
            lever[i] = lev
        return lever

    def _self_pairs(self, links: list[int], mv: dict, held: set[int], margin: float) -> np.ndarray:
        """The body's own link pairs whose relative pose the planned joints change (ACM-enabled)."""
        body, acm = self.model.body, self.model.world.acm
        self_pairs = []
        if body.self_collision:
            for a_i, a in enumerate(links):
                for b in links[a_i + 1:]:
                    if mv[a] == mv[b] or not (mv[a] or mv[b]):
                        continue  # the planned joints cannot change their relative pose
                    ra, rb = body.link_refs[a], body.link_refs[b]
                    if acm.is_disabled(ra, rb):
                        continue
                    k = (a, body.uid, b)
                    self_pairs.append((a, b))
                    self.labels[k] = f"{ra}<->{rb}"
                    self.thresholds[k] = float(acm.threshold(ra, rb, margin))
                    only_a = self.mask[a] * (1.0 - self.mask[b])
                    only_b = self.mask[b] * (1.0 - self.mask[a])
                    if a in held or b in held:  # a held link does not move: the other's full motion
                        only_a, only_b = self.mask[a], self.mask[b]
                    self.pair_mask[k] = only_a * self.lever[a] + only_b * self.lever[b]
        return np.array(self_pairs, dtype=int).reshape(-1, 2)

    def _external_pairs(self, margin: float) -> None:
        """Every moving link against every collision link of the other bodies (ACM-enabled), with
        the other links' boxes for the AABB pre-test."""
        world, body, acm = self.model.world, self.model.body, self.model.world.acm
        ext = []
        for other in world.bodies.values():
            if other is body:
                continue
            for lb in sorted(other.link_refs):
                if not self._has_shape(other.uid, lb):
                    continue
                lo, hi = pb.getAABB(other.uid, lb, physicsClientId=self.cid)
                ext.append((other, lb, np.asarray(lo), np.asarray(hi)))
        self.ext = ext
        self.ext_lo = np.array([e[2] for e in ext]).reshape(-1, 3)
        self.ext_hi = np.array([e[3] for e in ext]).reshape(-1, 3)
        pairs = []
        for a in self.moving:
            for k, (other, lb, _, _) in enumerate(ext):
                ra, rb = body.link_refs[a], other.link_refs[lb]
                if not acm.is_disabled(ra, rb):
                    pairs.append((a, k))
                    key = (a, other.uid, lb)
                    self.labels[key] = f"{ra}<->{rb}"
                    self.thresholds[key] = float(acm.threshold(ra, rb, margin))
                    self.pair_mask[key] = self.lever[a]
        self.ext_pairs = np.array(pairs, dtype=int).reshape(-1, 2)

    def _record(self, out: list, key: PairKey, cp) -> None:
        out.append(PairDistance(key, np.asarray(cp[5]), np.asarray(cp[6]), np.asarray(cp[7]), float(cp[8]),
                                self.thresholds[key], self.labels[key]))

    def query(self, max_distance: float) -> list[PairDistance]:
        """Pairs closer than ``max_distance`` at the body's current state."""
        cid, uid = self.cid, self.uid
        lo_hi = {i: pb.getAABB(uid, i, physicsClientId=cid) for i in self.links}
        out: list[PairDistance] = []
        d = max_distance
        if len(self.ext_pairs):
            A = self.ext_pairs[:, 0]
            alo = np.array([lo_hi[a][0] for a in A])
            ahi = np.array([lo_hi[a][1] for a in A])
            blo = self.ext_lo[self.ext_pairs[:, 1]]
            bhi = self.ext_hi[self.ext_pairs[:, 1]]
            hit = np.all((alo - d <= bhi) & (blo - d <= ahi), axis=1)
            for a, k in self.ext_pairs[hit]:
                other, lb = self.ext[k][0], self.ext[k][1]
                key = (int(a), other.uid, int(lb))
                for cp in pb.getClosestPoints(uid, other.uid, d, int(a), int(lb), physicsClientId=cid):
                    self._record(out, key, cp)
        if len(self.self_pairs):
            alo = np.array([lo_hi[a][0] for a in self.self_pairs[:, 0]])
            ahi = np.array([lo_hi[a][1] for a in self.self_pairs[:, 0]])
            blo = np.array([lo_hi[b][0] for b in self.self_pairs[:, 1]])
            bhi = np.array([lo_hi[b][1] for b in self.self_pairs[:, 1]])
            hit = np.all((alo - d <= bhi) & (blo - d <= ahi), axis=1)
            for a, b in self.self_pairs[hit]:
                key = (int(a), uid, int(b))
                for cp in pb.getClosestPoints(uid, uid, d, int(a), int(b), physicsClientId=cid):
                    self._record(out, key, cp)
        return out

    def query_pairs(self, keys: Iterable[PairKey], max_distance: float) -> list[PairDistance]:
        """Only the given pairs, closer than ``max_distance``."""
        out: list[PairDistance] = []
        cid, uid = self.cid, self.uid
        for key in keys:
            a, ub, lb = key
            for cp in pb.getClosestPoints(uid, ub, max_distance, a, lb, physicsClientId=cid):
                self._record(out, key, cp)
        return out


def closest_pairs(model: BulletModel, max_distance: float, margin: float) -> list[PairDistance]:
    """Close pairs of the model's body at its current state, ACM-filtered (see :class:`PairQuery`)."""
    return PairQuery(model, margin).query(max_distance)


class CollisionTerm(ConstraintTerm):
    """Swept signed-distance constraint over the whole trajectory (rows ``threshold - sd <= 0``).

    Args:
        model: the VKC body model (its world supplies the other bodies and the ACM).
        options: :class:`CollisionOptions`.
        name: term name.
        held: link indices held by a closed chain (see the module docstring).
    """

    kind = "ineq"

    def __init__(self, model: BulletModel, options: CollisionOptions | None = None,
                 name: str = "collision", held: Iterable[int] = ()) -> None:
        self.model = model
        self.opts = options or CollisionOptions()
        self.coeff = self.opts.coeff
        self.name = name
        #: pair -> lowered threshold (pairs already closer than the margin at q_1)
        self.relax: dict[PairKey, float] = {}
        self._query = PairQuery(model, self.opts.margin, held)
        self._cache = None
        #: per pair, its links' displacement bound per unit joint motion (see :class:`PairQuery`)
        self.pair_mask = self._query.pair_mask
        self._levers = np.array([model.body.lever[n] for n in model.joint_names])

    # -- thresholds ----------------------------------------------------------------------------------
    def close_pairs(self, max_distance: float) -> list[PairDistance]:
        """The pairs closer than ``max_distance`` at the model's current state."""
        return self._query.query(max_distance)

    @property
    def pair_keys(self) -> list[PairKey]:
        """Every pair the term checks."""
        return list(self._query.thresholds)

    def lower_thresholds(self, pairs: Iterable[PairDistance], floor: float) -> None:
        """Pairs closer than their threshold (not penetrating) get it lowered to their distance
        less 1 mm, never below ``floor`` (>= 0)."""
        for p in pairs:
            if 0.0 <= p.distance < p.threshold:
                thr = max(p.distance - 1e-3, floor)
                self.relax[p.key] = min(self.relax.get(p.key, p.threshold), thr)
        self.invalidate()

    def set_relax(self, relax: dict[PairKey, float]) -> None:
        """Replace the lowered thresholds (pair -> threshold)."""
        self.relax = dict(relax)
        self.invalidate()

    def invalidate(self) -> None:
        """Forget the cached swept samples (after the thresholds changed)."""
        self._cache = None

    # -- per state ---------------------------------------------------------------------------------
    def pairs_at(self, q: np.ndarray, max_distance: float | None = None,
                  keys: Iterable[PairKey] | None = None) -> list[tuple[float, PairDistance]]:
        """(threshold - sd, pair) per close pair at state q (the closest point of each pair)."""
        self.model.set(q)
        d = self.opts.active_distance if max_distance is None else max_distance
        found = self._query.query(d) if keys is None else self._query.query_pairs(keys, d)
        best: dict[PairKey, tuple[float, PairDistance]] = {}
        for p in found:
            val = self.threshold_of(p) - p.distance
            old = best.get(p.key)
            if old is None or val > old[0]:
                best[p.key] = (val, p)
        return list(best.values())

    def _gradient(self, p: PairDistance, cache: dict) -> np.ndarray:
        """d(threshold - sd)/dq at the body's current state."""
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

    def threshold_of(self, p: PairDistance) -> float:
        """The distance pair p must keep: its threshold, or the lower one it was relaxed to."""
        return min(p.threshold, self.relax.get(p.key, p.threshold))

    def resolution_for(self, thr: float) -> float:
        """Sample spacing (largest displacement between sub-states) for a pair that must keep
        ``thr``: the options' ``swept_resolution``, finer for a threshold lowered below half of it
        (a distance drops by at most half the spacing between samples; at 4 cm, a base held 1 mm
        from a door frame went 2.5 mm into it between samples), at least 2 mm."""
        return min(self.opts.swept_resolution, max(2.0 * thr, 2e-3))

    # -- over the trajectory -----------------------------------------------------------------------
    def swept_pairs(self, X: np.ndarray):
        """Rows (segment, pair) -> worst sample over the segment, and the sampled states; cached
        for the trajectory X."""
        key = X.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        o = self.opts
        T = X.shape[0]
        W = [np.abs(X[t + 1] - X[t]) for t in range(T - 1)]
        Lm = self._query.lever_matrix
        Dmax = [float(np.max(Lm @ w, initial=0.0)) for w in W]  # largest link displacement bound
        step_pairs, reach = [], []
        for t in range(T):
            near = max(Dmax[t - 1] if t > 0 else 0.0, Dmax[t] if t < T - 1 else 0.0)
            reach.append(max(o.active_distance, near / 2 + o.margin + 1e-6))
            step_pairs.append(self.pairs_at(X[t], reach[t]))
        rows: dict[tuple[int, PairKey], tuple[float, int, float, PairDistance]] = {}
        states: list[np.ndarray] = [X[t] for t in range(T)]
        floor = o.margin - o.active_distance  # rows below this value are inactive

        def put(seg, val, si, alpha, p):
            if val < floor:
                return
            k = (seg, p.key)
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
            if Dmax[t] <= o.swept_resolution:
                continue
            refine_segment(self, t, X, W[t], step_pairs, reach, states, put)
        out = (rows, states)
        self._cache = (key, out)
        return out

    def linearize(self, X: np.ndarray) -> Linearization:
        T, n = X.shape
        rows, states = self.swept_pairs(X)
        by_state: dict[int, list] = {}
        for (seg, _k), (val, si, a, p) in rows.items():
            by_state.setdefault(si, []).append((seg, val, a, p))
        vals, labels, data, ri, ci = [], [], [], [], []
        r = 0
        for si in sorted(by_state):
            self.model.set(states[si])
            cache: dict = {}
            for seg, val, a, p in by_state[si]:
                g = self._gradient(p, cache)
                vals.append(val)
                labels.append(f"{self.name}[segment {seg}, alpha {a:.2f}] {p.label}")
                if a == 0.0 or a == 1.0:
                    data.append(g)
                    ci.append(np.arange(n) + (seg + int(a)) * n)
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
        rows, _ = self.swept_pairs(X)
        return np.array([v[0] for v in rows.values()], dtype=float)

    # -- single states (IK, diagnosis) -------------------------------------------------------------
    def state_clearance(self, q: np.ndarray) -> float:
        """Smallest ``sd - threshold`` over close pairs at state q (``+inf`` if none is close)."""
        return -max((v for v, _ in self.pairs_at(np.asarray(q, float))), default=-math.inf)

    def state_residual(self, q: np.ndarray, extra: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """Hinge rows ``max(threshold + extra - sd, 0)`` and their Jacobian at state q (for IK)."""
        q = np.asarray(q, float)
        pairs = [(v + extra, p) for v, p in self.pairs_at(q) if v + extra > 0]
        n = len(self.model.joint_names)
        if not pairs:
            return np.zeros(0), np.zeros((0, n))
        cache: dict = {}
        J = np.array([self._gradient(p, cache) for _, p in pairs])
        return np.array([v for v, _ in pairs]), J

    def state_rows(self, q: np.ndarray, want_jac: bool):
        """(value, gradient or None, label) per close pair at state q (the rows behind
        :meth:`state_residual`, by pair, for diagnosis)."""
        pairs = self.pairs_at(np.asarray(q, float))
        cache: dict = {}
        return [(v, self._gradient(p, cache) if want_jac else None, p.label) for v, p in pairs]
