"""Initial trajectories for trajopt: goal IK, an obstacle-avoiding base path, interpolation.

Following the authors' initialisation (IK goal, A* base path over the base footprint, joints
interpolated linearly) with three changes, each for a stated reason:

* the goal IK solves the problem's *own* terminal constraints (goal + closed-chain rows at q_T) by
  damped least squares with random restarts (``rng``), and rejects goals in collision; the result is
  therefore consistent with what the optimiser must satisfy;
* the A* grid is built around the start and goal (not a fixed map centred at the origin) and cells
  are checked lazily, only when the search reaches them;
* the base path is shortcut (line of sight on the grid) and the T steps are spaced uniformly in arc
  length, not in waypoint index, so the per-step velocity bound sees an even motion.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt.bullet_model import BulletModel
from vkc_up.motion.trajopt.problem import StateFunction

__all__ = [
    "GridOptions",
    "IKOptions",
    "base_links",
    "base_path",
    "chain_continuation",
    "goal_ik",
    "interpolate_trajectory",
    "resample_polyline",
]


@dataclass
class IKOptions:
    """Options of the goal IK.

    Attributes:
        restarts: number of seeds tried (the first is the given seed).
        max_iter: damped-least-squares iterations per seed.
        damping: Levenberg-Marquardt damping λ (scaled by the residual norm).
        tol: a seed succeeds when the largest violation is below this.
        seed_spread: random seeds are drawn uniformly in ``seed ± seed_spread`` (clipped to the limits).
    """

    restarts: int = 30
    max_iter: int = 100
    damping: float = 1e-3
    tol: float = 1e-4
    seed_spread: float = 1.5


def _residual(fns: Sequence[tuple[StateFunction, str]], q: np.ndarray):
    rs, Js = [], []
    for fn, kind in fns:
        v, J = fn(q)
        if kind == "ineq":
            act = v > 0
            rs.append(v[act])
            Js.append(J[act])
        else:
            rs.append(v)
            Js.append(J)
    r = np.concatenate(rs) if rs else np.zeros(0)
    J = np.vstack(Js) if Js else np.zeros((0, q.size))
    return r, J


def _dls(fns, q, lo, hi, o: IKOptions, avoid) -> tuple[np.ndarray, float]:
    """Damped least squares on the goal rows (and the collision rows ``avoid`` if given)."""
    err = math.inf
    for _ in range(o.max_iter):
        r, J = _residual(fns, q)
        err = float(np.max(np.abs(r))) if r.size else 0.0
        if avoid is not None:
            rc, Jc = avoid(q)
            if err < o.tol and not rc.size:
                break
            if rc.size:
                r = np.concatenate([r, rc])
                J = np.vstack([J, Jc])
        elif err < o.tol:
            break
        lam = o.damping + 1e-2 * float(r @ r)
        H = J.T @ J + lam * np.eye(q.size)
        dq = -np.linalg.solve(H, J.T @ r)
        nrm = float(np.max(np.abs(dq)))
        if nrm > 0.3:
            dq *= 0.3 / nrm
        q = np.clip(q + dq, lo, hi)
    r, _ = _residual(fns, q)
    return q, (float(np.max(np.abs(r))) if r.size else 0.0)


def goal_ik(fns: Sequence[tuple[StateFunction, str]], q_seed: np.ndarray, lower: np.ndarray,
            upper: np.ndarray, rng: np.random.Generator, *, is_valid: Callable[[np.ndarray], bool] | None = None,
            options: IKOptions | None = None, sample: Callable[[np.random.Generator], np.ndarray] | None = None,
            avoid: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
            ) -> tuple[np.ndarray | None, str]:
    """Find q with every ``(fn, kind)`` satisfied (``eq``: fn == 0, ``ineq``: fn <= 0) within limits.

    Args:
        fns: per-state functions and kinds (goal rows and closed-chain rows at q_T).
        q_seed: first seed (typically q_1).
        lower, upper: joint limits.
        rng: randomness for the restarts.
        is_valid: extra acceptance test (collision-free); a solution failing it is discarded.
        options: :class:`IKOptions`.
        sample: seed sampler for restarts (default: uniform in q_seed ± seed_spread).
        avoid: collision residual ``q -> (r >= 0, J)``; when a solution fails ``is_valid``, damped
            least squares continues on the goal rows stacked with these rows, pushing the state out
            of collision while keeping the goal.

    Returns:
        (q, "") on success, (None, reason) otherwise.
    """
    o = options or IKOptions()
    lo = np.where(np.isfinite(lower), lower, -1e9)
    hi = np.where(np.isfinite(upper), upper, 1e9)
    best_err, n_invalid = math.inf, 0
    for k in range(o.restarts):
        if k == 0:
            q = np.clip(np.asarray(q_seed, float), lo, hi)
        elif sample is not None:
            q = np.clip(sample(rng), lo, hi)
        else:
            q = np.clip(q_seed + rng.uniform(-o.seed_spread, o.seed_spread, q_seed.size), lo, hi)
        q, err = _dls(fns, q, lo, hi, o, None)
        best_err = min(best_err, err)
        if err < o.tol:
            if is_valid is None or is_valid(q):
                return q, ""
            if avoid is not None:
                q2, err2 = _dls(fns, q, lo, hi, o, avoid)
                if err2 < o.tol and is_valid(q2):
                    return q2, ""
            n_invalid += 1
    if n_invalid:
        return None, (f"goal IK: {n_invalid} of {o.restarts} seeds reached the goal but every such "
                      f"configuration is in collision")
    return None, (f"goal IK: no configuration within the joint limits reaches the goal "
                  f"(best residual {best_err:.3g} over {o.restarts} seeds; out of reach?)")


def chain_continuation(chain: Sequence[StateFunction], joint: int, goal: float, q_start: np.ndarray,
                       T: int, lower: np.ndarray, upper: np.ndarray, *,
                       avoid: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
                       options: IKOptions | None = None) -> np.ndarray:
    """Initial trajectory for a closed chain: the object joint ``joint`` moves linearly to ``goal``
    over T steps; at each step damped least squares (warm-started at the previous state) restores
    the chain rows ``chain`` (== 0) and pushes out of collision (``avoid`` rows). The result is an
    initialisation, not a verified path: the optimiser and the acceptance checks do the rest.
    """
    o = options or IKOptions()
    lo = np.where(np.isfinite(lower), lower, -1e9)
    hi = np.where(np.isfinite(upper), upper, 1e9)
    n = q_start.size
    X = np.repeat(np.asarray(q_start, float)[None], T, axis=0)
    q = X[0].copy()
    for t in range(1, T):
        v = q_start[joint] + (goal - q_start[joint]) * t / (T - 1)
        q[joint] = v
        for _ in range(20):
            rs, Js = [], []
            for fn in chain:
                r, J = fn(q)
                rs.append(r)
                Js.append(J)
            e = np.zeros((1, n))
            e[0, joint] = 1.0
            rs.append(np.array([q[joint] - v]))  # weaker than the chain rows: the chain comes first
            Js.append(e)
            if avoid is not None:
                rc, Jc = avoid(q)
                if rc.size:
                    rs.append(rc)
                    Js.append(Jc)
            r = np.concatenate(rs)
            J = np.vstack(Js)
            if float(np.max(np.abs(r))) < o.tol:
                break
            lam = o.damping + 1e-2 * float(r @ r)
            dq = -np.linalg.solve(J.T @ J + lam * np.eye(n), J.T @ r)
            nrm = float(np.max(np.abs(dq)))
            if nrm > 0.2:
                dq *= 0.2 / nrm
            q = np.clip(q + dq, lo, hi)
        X[t] = q
    return X


# ---------------------------------------------------------------------------------------- base path
@dataclass
class GridOptions:
    """Options of the base-footprint grid search.

    Attributes:
        resolution: cell size (m) (authors 0.05-0.1).
        padding: the grid spans the start/goal bounding box grown by this much (m).
        clearance: a cell is free when every base link keeps at least this distance to other bodies.
        max_cells: refuse grids larger than this (then the straight line is used).
    """

    resolution: float = 0.1
    padding: float = 2.0
    clearance: float = 0.05
    max_cells: int = 250_000


def base_links(model: BulletModel, base_joints: Sequence[str]) -> list[int]:
    """Link indices of the body moved by ``base_joints`` only (the base footprint).

    Structural: a link belongs to the footprint when the movable joints on its path to the root are
    all base joints (and there is at least one).
    """
    b = model.body
    jname = {j: n for n, j in b.joints.items()}
    bset = set(base_joints)
    out = []
    for idx in b.link_refs:
        if idx < 0:
            continue
        seen, i = set(), idx
        while i >= 0:
            if i in jname:
                seen.add(jname[i])
            i = b.parent[i]
        if seen and seen <= bset:
            out.append(idx)
    return out


def _footprint_free(model: BulletModel, links: Sequence[int], clearance: float) -> bool:
    world, body = model.world, model.body
    acm = world.acm
    for other in world.bodies.values():
        if other is body:
            continue
        for la in links:
            for cp in pb.getClosestPoints(body.uid, other.uid, clearance, linkIndexA=la,
                                          physicsClientId=world.cid):
                ra, rb = body.link_refs[cp[3]], other.link_refs[cp[4]]
                if not acm.is_disabled(ra, rb) and cp[8] < acm.threshold(ra, rb, clearance):
                    return False
    return True


def base_path(model: BulletModel, base_joints: Sequence[str], q_start: np.ndarray, q_goal: np.ndarray,
              options: GridOptions | None = None) -> tuple[np.ndarray, str]:
    """8-connected A* over the base footprint from q_start's (x, y) to q_goal's (x, y).

    The footprint is placed at each cell with the base yaw and every other joint of q_start.

    Args:
        model: the VKC body model.
        base_joints: names of the base x, y (and yaw) joints among ``model.joint_names``; the first
            two are x and y.
        q_start, q_goal: planned states.
        options: :class:`GridOptions`.

    Returns:
        (polyline (k, 2) from start to goal, "") — or (straight segment, reason) when no grid path
        exists or the grid is too large; the caller may still optimise from the straight line.
    """
    o = options or GridOptions()
    names = list(model.joint_names)
    ix, iy = names.index(base_joints[0]), names.index(base_joints[1])
    s = np.array([q_start[ix], q_start[iy]])
    g = np.array([q_goal[ix], q_goal[iy]])
    straight = np.vstack([s, g])
    if np.linalg.norm(g - s) < o.resolution:
        return straight, ""
    links = base_links(model, base_joints)
    if not links:
        return straight, "no base footprint links"
    grid = _BaseGrid(model, links, (ix, iy), q_start, s, g, o)
    if grid.nx * grid.ny > o.max_cells:
        return straight, f"base grid of {grid.nx}x{grid.ny} cells exceeds max_cells"
    cells = grid.astar()
    model.invalidate()
    if cells is None:
        return straight, "no collision-free base path on the grid"
    simp = grid.shortcut(cells)
    model.invalidate()
    pts = np.array([grid.cell_xy(c) for c in simp])
    pts[0], pts[-1] = s, g
    return pts, ""


class _BaseGrid:
    """The base footprint's occupancy grid between two (x, y) points, its cells checked lazily
    with the other joints as in q_start."""

    MOVES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]

    def __init__(self, model: BulletModel, links, ixy: tuple[int, int], q_start: np.ndarray,
                 s: np.ndarray, g: np.ndarray, o: GridOptions) -> None:
        self.model, self.links, self.ixy, self.o = model, links, ixy, o
        self.lo = np.minimum(s, g) - o.padding
        hi = np.maximum(s, g) + o.padding
        self.nx = int(math.ceil((hi[0] - self.lo[0]) / o.resolution)) + 1
        self.ny = int(math.ceil((hi[1] - self.lo[1]) / o.resolution)) + 1
        self.q = np.array(q_start, float)
        self.cache: dict[tuple[int, int], bool] = {}
        self.cs, self.cg = self.to_cell(s), self.to_cell(g)

    def cell_xy(self, c) -> np.ndarray:
        return self.lo + np.array(c) * self.o.resolution

    def to_cell(self, p) -> tuple[int, int]:
        r = self.o.resolution
        return (int(round((p[0] - self.lo[0]) / r)), int(round((p[1] - self.lo[1]) / r)))

    def free(self, c) -> bool:
        """The footprint at cell ``c`` is clear (start and goal cells count as free)."""
        if c == self.cs or c == self.cg:
            return True
        v = self.cache.get(c)
        if v is None:
            x, y = self.cell_xy(c)
            self.q[self.ixy[0]], self.q[self.ixy[1]] = x, y
            self.model.set(self.q)
            v = self.cache[c] = _footprint_free(self.model, self.links, self.o.clearance)
        return v

    def astar(self) -> list[tuple[int, int]] | None:
        """8-connected A* without corner cutting; the cells from start to goal, or None."""
        cs, cg = self.cs, self.cg
        gscore = {cs: 0.0}
        parent: dict[tuple[int, int], tuple[int, int]] = {}
        heap = [(math.dist(cs, cg), 0.0, cs)]
        closed = set()
        while heap:
            _, gc, c = heapq.heappop(heap)
            if c in closed:
                continue
            if c == cg:
                cells = [cg]
                while cells[-1] != cs:
                    cells.append(parent[cells[-1]])
                return cells[::-1]
            closed.add(c)
            for nb, step in self._neighbours(c, closed):
                ng = gc + step
                if ng < gscore.get(nb, math.inf):
                    gscore[nb] = ng
                    parent[nb] = c
                    heapq.heappush(heap, (ng + math.dist(nb, cg), ng, nb))
        return None

    def _neighbours(self, c, closed):
        for dx, dy in self.MOVES:
            nb = (c[0] + dx, c[1] + dy)
            if not (0 <= nb[0] < self.nx and 0 <= nb[1] < self.ny) or nb in closed:
                continue
            if not self.free(nb):
                continue
            if dx and dy and not (self.free((c[0] + dx, c[1])) and self.free((c[0], c[1] + dy))):
                continue  # no corner cutting
            yield nb, math.hypot(dx, dy)

    def visible(self, a, b) -> bool:
        n = max(abs(b[0] - a[0]), abs(b[1] - a[1])) * 2
        for k in range(1, n):
            t = k / n
            c = (int(round(a[0] + t * (b[0] - a[0]))), int(round(a[1] + t * (b[1] - a[1]))))
            if not self.free(c):
                return False
        return True

    def shortcut(self, cells: list) -> list:
        """The path's cells reduced to the farthest visible one from each kept cell."""
        simp = [cells[0]]
        i = 0
        while i < len(cells) - 1:
            j = len(cells) - 1
            while j > i + 1 and not self.visible(cells[i], cells[j]):
                j -= 1
            simp.append(cells[j])
            i = j
        return simp


def resample_polyline(pts: np.ndarray, T: int) -> np.ndarray:
    """T points spaced uniformly in arc length along the polyline ``pts`` (k, d)."""
    pts = np.asarray(pts, float)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(pts[:1], T, axis=0)
    u = np.linspace(0.0, s[-1], T)
    return np.stack([np.interp(u, s, pts[:, d]) for d in range(pts.shape[1])], axis=1)


def interpolate_trajectory(q_start: np.ndarray, q_goal: np.ndarray, T: int,
                           base_xy: np.ndarray | None = None, base_idx: tuple[int, int] | None = None,
                           wrap: Sequence[int] = (), lower: np.ndarray | None = None,
                           upper: np.ndarray | None = None) -> np.ndarray:
    """Initial (T, n) trajectory: joints linear from q_start to q_goal, base (x, y) along a path.

    Args:
        q_start, q_goal: end states.
        T: number of steps.
        base_xy: optional polyline (k, 2) for the base x, y columns ``base_idx``.
        base_idx: columns of base x and y.
        wrap: columns of angles to wrap to within ±π of their start before interpolating (only where
            the wrapped goal stays within ``lower`` / ``upper``).
    """
    q_start = np.asarray(q_start, float)
    q_goal = np.array(q_goal, float)
    for i in wrap:
        w = q_start[i] + (q_goal[i] - q_start[i] + math.pi) % (2 * math.pi) - math.pi
        inside = (lower is None or w >= lower[i] - 1e-9) and (upper is None or w <= upper[i] + 1e-9)
        if inside:  # the short way round, unless it leaves the joint's limits
            q_goal[i] = w
    s = np.linspace(0.0, 1.0, T)[:, None]
    X = (1 - s) * q_start[None] + s * q_goal[None]
    if base_xy is not None:
        if base_idx is None:
            raise MotionError("interpolate_trajectory: base_xy given without base_idx")
        P = resample_polyline(base_xy, T)
        X[:, base_idx[0]] = P[:, 0]
        X[:, base_idx[1]] = P[:, 1]
    X[0] = q_start
    return X
