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

__all__ = ["CollisionOptions", "CollisionTerm", "PairDistance", "closest_pairs"]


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
    max_substeps: int = 16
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


def closest_pairs(model: BulletModel, max_distance: float, margin: float) -> list[PairDistance]:
    """Close pairs of the model's body at its current state, ACM-filtered (see module docstring)."""
    world = model.world
    body = model.body
    acm = world.acm
    cid = world.cid
    out: list[PairDistance] = []
    refs_a = body.link_refs
    for other in world.bodies.values():
        same = other is body
        if same and not body.self_collision:
            continue
        pts = pb.getClosestPoints(body.uid, other.uid, max_distance, physicsClientId=cid)
        for cp in pts:
            la, lb = cp[3], cp[4]
            if same and la >= lb:
                continue
            ra, rb = refs_a[la], other.link_refs[lb]
            if acm.is_disabled(ra, rb):
                continue
            thr = acm.threshold(ra, rb, margin)
            out.append(PairDistance(la, other.uid, lb, np.asarray(cp[5]), np.asarray(cp[6]),
                                    np.asarray(cp[7]), float(cp[8]), float(thr), f"{ra}<->{rb}"))
    return out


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

    def _substeps(self, qa: np.ndarray, qb: np.ndarray, ends_clear: bool) -> int:
        o = self.opts
        m = self.model
        world = m.world
        k = world.motion_steps(m.body, m.joint_names, qa, qb, resolution=o.swept_resolution)
        if k <= 1:
            return 1
        D = k * o.swept_resolution  # upper bound on the displacement
        if ends_clear and D / 2 < o.active_distance - o.margin:
            return 1
        return min(k, o.max_substeps)

    def _rows_at(self, q: np.ndarray, want_jac: bool):
        m = self.model
        m.set(q)
        pairs = closest_pairs(m, self.opts.active_distance, self.opts.margin)
        rows = []
        relax = self.relax
        for p in pairs:
            thr = p.threshold if not relax or p.label not in relax else min(p.threshold, relax[p.label])
            val = thr - p.distance
            if not want_jac:
                rows.append((val, None, p.label))
                continue
            Ja = m.point_jacobian(p.link_a, p.point_a)[:3]
            g = p.normal @ Ja
            if p.body_b == m.uid:
                Jb = m.point_jacobian(p.link_b, p.point_b)[:3]
                g = g - p.normal @ Jb
            rows.append((val, -g, p.label))
        return rows

    def _collect(self, X: np.ndarray, want_jac: bool):
        T, n = X.shape
        vals, labels = [], []
        data, ri, ci = [], [], []
        r = 0

        def add(rows, t, alpha, tag):
            nonlocal r
            for val, g, lab in rows:
                vals.append(val)
                labels.append(f"{self.name}[{tag}] {lab}")
                if want_jac:
                    if alpha == 0.0:
                        data.append(g)
                        ri.append(np.full(n, r))
                        ci.append(np.arange(n) + t * n)
                    else:
                        data.append(np.concatenate([(1 - alpha) * g, alpha * g]))
                        ri.append(np.full(2 * n, r))
                        ci.append(np.arange(2 * n) + t * n)
                r += 1

        ends = []
        for t in range(T):
            rows = self._rows_at(X[t], want_jac)
            ends.append(not rows)
            add(rows, t, 0.0, f"step {t}")
        for t in range(T - 1):
            k = self._substeps(X[t], X[t + 1], ends[t] and ends[t + 1])
            for j in range(1, k):
                a = j / k
                rows = self._rows_at((1 - a) * X[t] + a * X[t + 1], want_jac)
                add(rows, t, a, f"step {t}+{a:.2f}")
        values = np.asarray(vals, dtype=float)
        if not want_jac:
            return values, None, labels
        if data:
            jac = sp.csr_matrix((np.concatenate(data), (np.concatenate(ri), np.concatenate(ci))),
                                shape=(r, T * n))
        else:
            jac = sp.csr_matrix((0, T * n))
        return values, jac, labels

    def linearize(self, X: np.ndarray) -> Linearization:
        values, jac, labels = self._collect(X, True)
        return Linearization(values, jac, tuple(labels))

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        return self._collect(X, False)[0]

    def state_clearance(self, q: np.ndarray) -> float:
        """Smallest ``sd - threshold`` over close pairs at state q (``+inf`` if none is close)."""
        rows = self._rows_at(np.asarray(q, float), False)
        return -max((v for v, _, _ in rows), default=-math.inf)
