"""Verified inverse kinematics: damped least squares on the body's kinematic chain, random restarts.

``pybullet.calculateInverseKinematics`` is approximate and may leave joint limits; this solver iterates
damped least squares (DLS) on the geometric Jacobian of the target link,

    dq = J^T (J J^T + lambda^2 I)^-1 e,   e = [p* - p ; log(R* R^T)],

evaluated on the link's :class:`~vkc_up.kinematics.serial.SerialChain` built from the frames PyBullet
loaded the body with (:mod:`vkc_up.motion.body_chain`; PyBullet's joints are set only for the
verification), clamps every iterate to the joint limits, restarts from seeds drawn with ``numpy.random.default_rng``
and accepts a solution only if it is *verified*: position error <= ``pos_tol`` (1 mm), orientation
error <= ``rot_tol`` (0.01 rad), inside the limits and (optionally) collision-free in the world.

A target may leave the rotation about a world axis free (``free_axis``, e.g. yaw free for placing an
object on a table): the goal orientation is then the member of the family ``Rot(a, phi) R*`` nearest
to the current orientation, re-chosen at every iteration.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np
import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.kinematics.se3 import jacobian_columns, quat_to_matrix, quats_to_matrices, rotation_log
from vkc_up.motion.body_chain import base_frame, body_chain, joint_terms
from vkc_up.motion.results import Contact, IKReport
from vkc_up.motion.world import Body, World

#: colliding pairs a failed solve keeps in its report (deepest first); the reason names three.
MAX_CONTACTS_KEPT = 5
REASON_PAIRS = 3
#: ``seed_sampler(rng, box_seed) -> seed or None`` (see :func:`solve_ik`).
SeedSampler = Callable[[np.random.Generator, Mapping[str, float]], "Mapping[str, float] | None"]
#: ``project(q) -> q``: maps an iterate (values in the solved joints' order) into the set the
#: solution must lie in (see :func:`solve_ik`).
Projection = Callable[[np.ndarray], np.ndarray]


@dataclass
class IKOptions:
    """Options of :func:`solve_ik`.

    Attributes:
        pos_tol: accepted position error (m).
        rot_tol: accepted orientation error (rad).
        max_iters: DLS iterations per restart.
        restarts: restarts after the first seed (each from a random seed).
        damping: DLS damping lambda.
        max_step: largest joint change per iteration (rad or m).
        check_collision: require the solution to be collision-free in the world.
        max_evaluations: stop restarting once the solve has done this many evaluations (DLS
            iterations and collision checks, counted by the world's
            :class:`~vkc_up.motion.budget.WorkMeter`; None = ``restarts`` alone bounds it).
    """

    pos_tol: float = 1e-3
    rot_tol: float = 0.01
    max_iters: int = 60
    restarts: int = 60
    damping: float = 0.02
    max_step: float = 0.3
    check_collision: bool = True
    max_evaluations: int | None = None


@dataclass
class IKTarget:
    """A pose for one link of a body.

    Attributes:
        link: link name in the body's URDF.
        position: world position (m).
        orientation: world quaternion (x, y, z, w).
        free_axis: world axis about which rotation is free (None = fully constrained).
    """

    link: str
    position: Sequence[float]
    orientation: Sequence[float]
    free_axis: Sequence[float] | None = None


@dataclass
class IKResult:
    """Outcome of :func:`solve_ik`.

    Attributes:
        success: a verified solution was found.
        q: the solution by joint name (the solved joints only), or None.
        pos_error: position error of the best candidate (m).
        rot_error: orientation error of the best candidate (rad).
        attempts: seeds tried.
        reason: why it failed ("" on success): one line, each cause counted once.
        time_s: wall time.
        candidates: every verified solution found.
        collisions: the :class:`CollisionTally` of the converged candidates rejected in collision.
        report: the :class:`~vkc_up.motion.results.IKReport` for the record (seeds, seeds rejected
            per cause, the deepest colliding pairs seen with their counts).
    """

    success: bool
    q: dict[str, float] | None
    pos_error: float = math.inf
    rot_error: float = math.inf
    attempts: int = 0
    reason: str = ""
    time_s: float = 0.0
    candidates: list[dict[str, float]] = field(default_factory=list)
    collisions: "CollisionTally" = field(default_factory=lambda: CollisionTally())
    report: IKReport | None = None


@dataclass
class CollisionTally:
    """The colliding pairs of the candidates a solve rejected in collision.

    Attributes:
        pairs: ``"a <-> b"`` -> (candidates it collided in, its deepest signed distance, m).
        closest: the shallowest deepest-penetration of any rejected candidate (m, <= 0): how close
            the solve came to a collision-free solution (``-inf`` when none collided).
        closest_pair: that candidate's deepest pair: the one contact left between the solve and a
            solution (a held tool in the fingers shows here, in every candidate, shallower than
            the deepest pairs of the others).
    """

    pairs: dict[str, tuple[int, float]] = field(default_factory=dict)
    closest: float = -math.inf
    closest_pair: str = ""

    def add(self, contacts) -> None:
        """Count the contacts of one rejected candidate."""
        if not contacts:
            return
        for c in contacts:
            key = f"{c.a} <-> {c.b}"
            n, d = self.pairs.get(key, (0, 0.0))
            self.pairs[key] = (n + 1, min(d, c.distance))
        deepest = min(contacts, key=lambda c: c.distance)
        if deepest.distance > self.closest:
            self.closest, self.closest_pair = deepest.distance, f"{deepest.a} <-> {deepest.b}"

    def worst(self, k: int) -> list[tuple[str, int, float]]:
        """The ``k`` deepest pairs: (pair, candidates, depth m)."""
        rows = sorted(self.pairs.items(), key=lambda kv: kv[1][1])[:k]
        return [(key, n, d) for key, (n, d) in rows]

    def summary(self, k: int = REASON_PAIRS) -> str:
        """One clause: the deepest pairs with their depths and counts, and the closest approach."""
        if not self.pairs:
            return ""
        pairs = ", ".join(f"{key} {d * 1000:.1f} mm x{n}" for key, n, d in self.worst(k))
        more = len(self.pairs) - min(k, len(self.pairs))
        return (f"deepest: {pairs}" + (f" and {more} more pairs" if more > 0 else "")
                + f"; closest candidate {self.closest * 1000:.1f} mm, {self.closest_pair}")


def axis_rotation(a: np.ndarray, phi: float) -> np.ndarray:
    """Rotation matrix about unit axis ``a`` by ``phi`` (Rodrigues)."""
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(phi) * k + (1 - math.cos(phi)) * (k @ k)


def nearest_free_rotation(r_target: np.ndarray, r_cur: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The member of ``{Rot(axis, phi) R_target}`` nearest to ``r_cur``.

    Maximises trace(Rot(a, phi) M) with M = R_target R_cur^T:
    phi* = atan2(tr([a]x M), tr(M) - a^T M a).
    """
    # on Python floats: this runs at every IK iteration of a target with a free axis
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = (r_target @ r_cur.T).tolist()
    a0, a1, a2 = axis.tolist()
    skew_trace = a0 * (m12 - m21) + a1 * (m20 - m02) + a2 * (m01 - m10)
    ama = (a0 * (m00 * a0 + m01 * a1 + m02 * a2) + a1 * (m10 * a0 + m11 * a1 + m12 * a2)
           + a2 * (m20 * a0 + m21 * a1 + m22 * a2))
    phi = -math.atan2(skew_trace, m00 + m11 + m22 - ama)
    s, c = math.sin(phi), 1.0 - math.cos(phi)
    # Rodrigues, I + s K + c K^2 with K^2 = a a^T - I
    rot = np.array([[1.0 + c * (a0 * a0 - 1.0), c * a0 * a1 - s * a2, c * a0 * a2 + s * a1],
                    [c * a0 * a1 + s * a2, 1.0 + c * (a1 * a1 - 1.0), c * a1 * a2 - s * a0],
                    [c * a0 * a2 - s * a1, c * a1 * a2 + s * a0, 1.0 + c * (a2 * a2 - 1.0)]])
    return rot @ r_target


def pose_error(world: World, body: Body, link_idx: int, target: IKTarget,
               r_target: np.ndarray, axis: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Current (position error vector, rotation error vector) of the link w.r.t. the target."""
    pos, orn = world.link_pose(body, link_idx)
    r_cur = quat_to_matrix(orn)
    rt = r_target if axis is None else nearest_free_rotation(r_target, r_cur, axis)
    return np.asarray(target.position, float) - pos, rotation_log(rt @ r_cur.T)


class Jacobian:
    """Geometric Jacobian of a point on a link over chosen joints, from PyBullet's link frames.

    Column j: revolute ``[a_j x (p - o_j); a_j]``, prismatic ``[a_j; 0]`` with the joint axis ``a_j``
    and origin ``o_j`` in the world (URDF: the joint frame is the child link's frame), plus each
    mimic follower's column scaled by its multiplier; the axes in the child's URDF frame come from
    :func:`~vkc_up.motion.body_chain.joint_terms` (PyBullet reports them in the centre-of-mass
    frame). Joints that are not ancestors of the link have zero columns. (PyBullet's own
    ``calculateJacobian`` goes through its inverse-dynamics tree, which rejects inertia tensors that
    are asymmetric by 1e-15.)
    """

    def __init__(self, world: World, body: Body, link_idx: int, names: Sequence[str]) -> None:
        self.world, self.body, self.link = world, body, link_idx
        if link_idx == -1:
            raise MotionError(f"ik: the base link of body {body.name!r} cannot be an IK target")
        anc = set()
        i = link_idx
        while i != -1:
            anc.add(i)
            i = body.parent[i]
        self.names = list(names)
        terms = [t for t in joint_terms(world, body, self.names) if t.index in anc]
        self.frames = sorted({t.index for t in terms} | {link_idx})
        row = {f: r for r, f in enumerate(self.frames)}
        self._link_row = row[link_idx]
        self._cols = [t.column for t in terms]
        self._col_rows = [row[t.index] for t in terms]
        self._col_axes = np.array([t.axis for t in terms], float).reshape(-1, 3, 1)
        self._col_prismatic = [t.prismatic for t in terms]
        self._mult = np.array([t.multiplier for t in terms], float)
        # a follower shares its driver's column: only then are columns summed
        self._summed = len(set(self._cols)) < len(self._cols)

    def __call__(self, point: Sequence[float] | None = None) -> np.ndarray:
        w, b = self.world, self.body
        states = pb.getLinkStates(b.uid, self.frames, computeForwardKinematics=True,
                                  physicsClientId=w.cid)
        j = np.zeros((6, len(self.names)))
        pos = np.array([st[4] for st in states], float)
        p = pos[self._link_row] if point is None else np.asarray(point, float)
        if self._cols:
            rows = self._col_rows
            # world axes R_j a_j, all columns in one call (each product as the 3x3 @ 3 it replaces)
            rot = quats_to_matrices([states[r][5] for r in rows])
            axes = np.matmul(rot, self._col_axes)[..., 0]
            cols = jacobian_columns(axes, pos[rows], self._col_prismatic, p)
            if self._summed:
                np.add.at(j, (slice(None), self._cols), cols * self._mult)
            else:
                j[:, self._cols] = cols
        return j


# long: half of it is the docstring of its eleven arguments; the restart loop reads best whole
def solve_ik(world: World, body: Body | str, joint_names: Sequence[str], target: IKTarget, *,
             rng: np.random.Generator, seed: Mapping[str, float] | None = None,
             seed_bounds: Mapping[str, tuple[float, float]] | None = None,
             options: IKOptions | None = None,
             accept: Callable[[dict[str, float]], bool] | None = None,
             n_solutions: int = 1,
             weights: Mapping[str, float] | None = None,
             seed_filter: Callable[[dict[str, float]], bool] | None = None,
             seed_sampler: SeedSampler | None = None,
             seed_slack: Mapping[str, float] | None = None,
             project: Projection | None = None) -> IKResult:
    """Solve for ``joint_names`` so that ``target.link`` reaches the target pose; verified.

    Joints of the body not in ``joint_names`` keep their current values. The world's joint values
    are restored before returning.

    Args:
        world: the world.
        body: the body (or its name) whose joints are solved.
        joint_names: joints to solve for.
        target: the pose goal.
        rng: random generator for the restart seeds.
        seed: first seed (default: the current values).
        seed_bounds: per-joint sampling ranges for restart seeds (default: the joint limits, revolute
            ranges clipped to [-pi, pi]); use it to sample a mobile base near the target.
        options: :class:`IKOptions`.
        accept: extra acceptance test on a verified, collision-free candidate.
        n_solutions: keep restarting until this many verified solutions are found (they are in
            ``result.candidates``; ``result.q`` is the first).
        weights: per-joint motion cost of the weighted least-norm step (default 1 each): the step
            minimises ``sum_i w_i dq_i^2``, so a cheaper joint moves more,
            ``dq = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1 e``.
        seed_filter: a random seed is redrawn (up to 30 times) while this returns False (e.g. a
            mobile base seed inside a table).
        seed_sampler: draws the random seeds instead of the seed box: called with the generator and
            a seed drawn from the box, it returns the seed to use (e.g. a base where the arm reaches
            the target, collision-free) or None when it found none (counted as a rejected seed).
        seed_slack: joints that stay within this distance of a random seed's value while iterating
            (a base seeded clear of a table is not pulled into it by the arm's error).
        project: applied to every iterate after the limits (e.g. a mobile base pushed back out of
            the obstacles' footprints), so the iterations slide along the set's border instead of
            converging to a posture that is then rejected in collision.

    Returns:
        IKResult (``success`` False with a reason when no verified solution was found).
    """
    t0 = time.perf_counter()
    mark = world.meter.count
    opt = options or IKOptions()
    b = body if isinstance(body, Body) else world.body(body)
    names = list(joint_names)
    _check_names(b, names, target)
    saved = world.get_q(b)
    dls = _DLS(world, b, names, target, opt, weights, project)
    slo, shi = _seed_box(b, names, dls.lo, dls.hi, seed_bounds)
    best = (math.inf, math.inf)
    result = IKResult(False, None)
    q0 = np.array([(seed or saved).get(n, saved[n]) for n in names], float)
    reasons: Counter = Counter()
    tally = result.collisions
    stopped = False
    try:
        for attempt in range(opt.restarts + 1):
            if attempt and opt.max_evaluations is not None and world.meter.since(mark) > opt.max_evaluations:
                stopped = True
                break
            result.attempts = attempt + 1
            if attempt == 0:
                q = np.clip(q0, dls.lo, dls.hi)
            else:
                q = _random_seed(rng, names, dls.lo, dls.hi, slo, shi, seed_filter, seed_sampler)
                if q is None:
                    reasons["no collision-free seed"] += 1
                    continue
            q, pe, re, why = dls.solve(q, _slack_box(names, q, seed_slack) if attempt else None)
            best = min(best, (pe, re))
            if not why:
                why = _rejection(world, b, names, q, opt, accept, tally)
            if why:
                reasons[why] += 1
                continue
            sol = dict(zip(names, map(float, q)))
            result.candidates.append(sol)
            if result.q is None:
                result.q, result.pos_error, result.rot_error = sol, pe, re
                result.success = True
            if len(result.candidates) >= n_solutions:
                break
    finally:
        world.set_q(b, saved)
    result.report = IKReport(result.attempts, dict(reasons),
                             tuple(Contact(key, n, d) for key, n, d in tally.worst(MAX_CONTACTS_KEPT)),
                             stopped)
    if not result.success:
        result.pos_error, result.rot_error = best
        result.reason = _failure_reason(target, result.attempts, best, reasons, stopped, tally)
    result.time_s = time.perf_counter() - t0
    return result


def _check_names(b: Body, names: list[str], target: IKTarget) -> None:
    for n in names:
        if n not in b.joints:
            raise MotionError(f"ik: body {b.name!r} has no movable joint {n!r}")
    if target.link not in b.link_index:
        raise MotionError(f"ik: body {b.name!r} has no link {target.link!r}")


def _seed_box(b: Body, names: list[str], lo: np.ndarray, hi: np.ndarray,
              seed_bounds: Mapping[str, tuple[float, float]] | None) -> tuple[np.ndarray, np.ndarray]:
    """Sampling ranges of the random seeds: the limits (revolute ones clipped to [-pi, pi]),
    narrowed by ``seed_bounds``."""
    slo, shi = lo.copy(), hi.copy()
    for i, n in enumerate(names):
        if b.joint_type[n] == "revolute":
            slo[i], shi[i] = max(lo[i], -math.pi), min(hi[i], math.pi)
        if seed_bounds and n in seed_bounds:
            slo[i] = max(lo[i], seed_bounds[n][0])
            shi[i] = min(hi[i], seed_bounds[n][1])
    return slo, shi


def _random_seed(rng: np.random.Generator, names: list[str], lo, hi, slo, shi,
                 seed_filter: Callable[[dict[str, float]], bool] | None,
                 seed_sampler: SeedSampler | None = None) -> np.ndarray | None:
    """A random seed in the seed box, redrawn up to 30 times while ``seed_filter`` rejects it, then
    handed to ``seed_sampler`` if given (None when the sampler finds no seed)."""
    q = np.clip(rng.uniform(slo, shi), lo, hi)
    for _ in range(30):
        if seed_filter is None or seed_filter(dict(zip(names, q))):
            break
        q = np.clip(rng.uniform(slo, shi), lo, hi)
    if seed_sampler is None:
        return q
    drawn = seed_sampler(rng, dict(zip(names, map(float, q))))
    return None if drawn is None else np.clip([drawn[n] for n in names], lo, hi)


def _failure_reason(target: IKTarget, attempts: int, best: tuple[float, float], reasons: Counter,
                    stopped: bool, tally: CollisionTally | None = None) -> str:
    """One line: seeds tried, the best error, each cause once with its count, and for the
    candidates in collision the deepest pairs and the closest approach."""
    clash = tally.summary() if tally is not None else ""
    causes = ", ".join(f"{why} {k}" + (f" ({clash})" if why == "in collision" and clash else "")
                       for why, k in reasons.most_common())
    if stopped:
        causes += ("; " if causes else "") + "evaluation budget exhausted"
    return (f"no verified IK for link {target.link!r} after {attempts} seeds "
            f"(best error {best[0] * 1000:.1f} mm, {best[1]:.3f} rad; {causes})")


def _slack_box(names: list[str], q: np.ndarray, slack: Mapping[str, float] | None):
    """Per-joint ``(lo, hi)`` keeping the joints in ``slack`` near their values in ``q``."""
    if not slack:
        return None
    d = np.array([slack.get(n, np.inf) for n in names])
    return q - d, q + d


def _rejection(world: World, b: Body, names: list[str], q: np.ndarray, opt: IKOptions,
               accept: Callable[[dict[str, float]], bool] | None, tally: CollisionTally) -> str:
    """Why the converged ``q`` is not a verified solution ("" if it is one): a cause without
    particulars, so causes count; a candidate in collision has all its pairs counted in ``tally``."""
    lo = np.array([b.limits[n][0] for n in names])
    hi = np.array([b.limits[n][1] for n in names])
    if np.any(q < lo - 1e-9) or np.any(q > hi + 1e-9):  # pragma: no cover - clipped in _DLS
        return "outside joint limits"
    if opt.check_collision:
        cs = world.contacts(first=True)
        if cs:
            with world.meter.uncounted():  # every pair of this candidate, for the failure's report
                tally.add(world.contacts())
            return "in collision"
    if accept is not None and not accept(dict(zip(names, map(float, q)))):
        world.set_q_array(b, names, q)
        return "rejected by the acceptance test"
    return ""


class _DLS:
    """Damped least squares from one seed (see the module docstring), limits clamped at every
    iterate (then the optional projection), weighted by per-joint motion costs."""

    def __init__(self, world: World, b: Body, names: list[str], target: IKTarget, opt: IKOptions,
                 weights: Mapping[str, float] | None, project: Projection | None = None) -> None:
        self.world, self.b, self.names, self.target, self.opt = world, b, names, target, opt
        self.project = project
        self.link = b.link_index[target.link]
        self.lo = np.array([b.limits[n][0] for n in names])
        self.hi = np.array([b.limits[n][1] for n in names])
        self.r_target = quat_to_matrix(target.orientation)
        self.axis = None
        if target.free_axis is not None:
            axis = np.asarray(target.free_axis, float)
            self.axis = axis / np.linalg.norm(axis)
        # the iterations evaluate the link on the chain, not in PyBullet: only the final q is set
        self.chain = body_chain(world, b, self.link, names)
        self.base = base_frame(world, b)
        self.position = np.asarray(target.position, float)
        self.jacobian: np.ndarray | None = None
        self.winv = np.array([1.0 / (weights or {}).get(n, 1.0) for n in names])
        self.damping = opt.damping ** 2 * np.eye(6)

    def error(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
        """(position error, rotation error, their norms) at ``q``; keeps the Jacobian there."""
        self.world.meter.tick()
        pose, self.jacobian = self.chain.pose_and_jacobian(q, self.base)
        r_cur = pose[:3, :3]
        rt = self.r_target if self.axis is None else nearest_free_rotation(self.r_target, r_cur, self.axis)
        ep, er = self.position - pose[:3, 3], rotation_log(rt @ r_cur.T)
        # sqrt(e . e): np.linalg.norm's own operations without its per-call overhead
        return ep, er, math.sqrt(ep.dot(ep)), math.sqrt(er.dot(er))

    def solve(self, q: np.ndarray, box=None) -> tuple[np.ndarray, float, float, str]:
        """Iterate from ``q`` (within the limits, narrowed by ``box`` = (lo, hi) if given);
        (q, position error, rotation error, "" or "did not converge"), the body left at q."""
        opt = self.opt
        lo, hi = (self.lo, self.hi) if box is None else (np.maximum(self.lo, box[0]), np.minimum(self.hi, box[1]))
        converged = False
        for it in range(opt.max_iters):
            ep, er, pe, re = self.error(q)
            if pe <= opt.pos_tol * 0.5 and re <= opt.rot_tol * 0.5:
                converged = True
                break
            if it == opt.max_iters // 2 and (pe > 0.05 or re > 0.5):
                break  # stalled far from the target: a new seed is cheaper
            j = self.jacobian
            e = np.concatenate([ep, er])
            jw = j * self.winv
            dq = jw.T @ np.linalg.solve(jw @ j.T + self.damping, e)
            m = float(np.abs(dq).max())
            if m > opt.max_step:
                dq *= opt.max_step / m
            q = np.minimum(np.maximum(q + dq, lo), hi)  # np.clip's result, without its wrapper
            if self.project is not None:
                q = np.minimum(np.maximum(self.project(q), lo), hi)
        _ep, _er, pe, re = self.error(q)
        self.world.set_q_array(self.b, self.names, q)
        ok = (converged or (pe <= opt.pos_tol and re <= opt.rot_tol)) and \
            pe <= opt.pos_tol and re <= opt.rot_tol
        return q, pe, re, "" if ok else "did not converge"


def link_pose_error(world: World, body: Body, link: str, position: Sequence[float],
                    orientation: Sequence[float]) -> tuple[float, float]:
    """(position error m, orientation error rad) of a link w.r.t. a pose, at the current values."""
    t = IKTarget(link, position, orientation)
    ep, er = pose_error(world, body, body.link_index[link], t, quat_to_matrix(orientation), None)
    return float(np.linalg.norm(ep)), float(np.linalg.norm(er))


def point_jacobian(world: World, body: Body, link_idx: int, point: Sequence[float],
                   names: Sequence[str]) -> np.ndarray:
    """3 x len(names) linear Jacobian of a world point rigidly attached to link ``link_idx``."""
    if link_idx < 0:
        return np.zeros((3, len(names)))
    return Jacobian(world, body, link_idx, names)(point)[:3]
