"""Geometric joint paths: validation, simplification, densification, splines, distance to the polyline.

A motion planner returns waypoints whose straight joint-space segments it has collision-checked. The
timing backends need a twice-differentiable path q(s), so they follow a cubic spline; but a spline
through sparse waypoints swings wide of the checked segments at corners, and a spline through every
waypoint of a jittery path (IK noise along a closed-chain continuation) has huge q'' and q‴, i.e.
needless accelerations and jerks. :class:`GeometricPath` therefore

1. *simplifies* the polyline (:func:`simplify`, Ramer–Douglas–Peucker: waypoints within
   ``simplify_tolerance`` of the kept polyline are dropped);
2. splines the kept waypoints over their cumulative chord length (or, as a fallback
   parameterisation, over the uniform point index) and, where the spline strays more than
   ``spline_tolerance`` from the *original* polyline, *densifies* those segments (points graded finer
   towards the waypoints, :func:`densify`) and splines again, halving the corner step when no new
   segment can be flagged.

The verification then measures the timed trajectory's distance to the original polyline
(:meth:`GeometricPath.distance_to_polyline`). Defaults: spline tolerance = a quarter of the
verification's path tolerance (0.005 of 0.02), simplification = a quarter of that.

Repeated waypoints: consecutive waypoints closer than ``repeat_tolerance`` (Euclidean, joint space)
are **rejected** by default with a TimingError naming both indices (bad input: a chord-length
parameterisation has a zero-length segment there). ``on_repeated="drop"`` removes them
instead, keeping the first of each run — for callers that concatenate paths end to start.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from vkc_up.errors import TimingError
from vkc_up.timing.limits import JointLimits, LimitArrays


@dataclass(frozen=True)
class PathOptions:
    """How a waypoint list becomes a geometric path.

    Attributes:
        on_repeated: ``"reject"`` (default) raises on consecutive repeated waypoints; ``"drop"`` removes them.
        repeat_tolerance: Consecutive waypoints closer than this (joint-space Euclidean) count as repeated.
        max_segment: Longest spacing when a segment is densified (joint-space Euclidean).
        corner_step: First densification step next to a waypoint (see :func:`densify`).
        spline_tolerance: Densify until the spline is this close to the polyline; None: a quarter of the
            verification's path tolerance.
        position_tolerance: Waypoints may exceed position limits by at most this much.
    """

    on_repeated: str = "reject"
    repeat_tolerance: float = 1e-9
    max_segment: float = 0.25
    corner_step: float = 0.02
    spline_tolerance: float | None = None
    position_tolerance: float = 1e-6


def validate_waypoints(
    path: np.ndarray | Sequence[Sequence[float]],
    joint_names: Sequence[str],
    limits: Mapping[str, JointLimits] | None = None,
    options: PathOptions | None = None,
) -> np.ndarray:
    """Check a waypoint array and return it as float (N, dof), repeated waypoints handled per options.

    Raises:
        TimingError: Fewer than 2 waypoints, wrong shape, NaN / inf (names index and joint), repeated
            waypoints (names the indices), joint names repeated or not matching the columns or the limits,
            a waypoint outside its position limits (names index and joint).
    """
    opts = options if options is not None else PathOptions()
    if opts.on_repeated not in ("reject", "drop"):
        raise TimingError(f"PathOptions.on_repeated must be 'reject' or 'drop', got {opts.on_repeated!r}")
    names = list(joint_names)
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise TimingError(f"joint names repeat: {dup}")
    try:
        q = np.array(path, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TimingError(f"path is not a numeric (N, dof) array: {exc}") from None
    if q.ndim != 2:
        raise TimingError(f"path must be a 2-D array (N waypoints, dof), got shape {q.shape}")
    if q.shape[1] != len(names):
        raise TimingError(
            f"path has {q.shape[1]} columns but {len(names)} joint names were given: {names}"
        )
    if q.shape[0] < 2:
        raise TimingError(f"path has {q.shape[0]} waypoint(s); at least 2 are needed")
    bad = ~np.isfinite(q)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise TimingError(f"path waypoint {i} joint '{names[j]}' is {q[i, j]} (not finite)")
    if limits is not None:
        arr = LimitArrays.of(names, limits)
        tol = opts.position_tolerance
        for side, viol in (("below lower", q < arr.lower - tol), ("above upper", q > arr.upper + tol)):
            if viol.any():
                i, j = np.argwhere(viol)[0]
                bound = arr.lower[j] if side.startswith("below") else arr.upper[j]
                raise TimingError(
                    f"path waypoint {i} joint '{names[j]}' = {q[i, j]:.6g} is {side} limit {bound:.6g}"
                )
    steps = np.linalg.norm(np.diff(q, axis=0), axis=1)
    repeated = np.flatnonzero(steps < opts.repeat_tolerance)
    if repeated.size:
        if opts.on_repeated == "reject":
            i = int(repeated[0])
            raise TimingError(
                f"path waypoints {i} and {i + 1} repeat (distance {steps[i]:.3g} <"
                f" {opts.repeat_tolerance:g}); {repeated.size} repeated pair(s) in all; remove them or use"
                " PathOptions(on_repeated='drop')"
            )
        keep = np.ones(len(q), dtype=bool)
        keep[repeated + 1] = False
        q = q[keep]
        if len(q) < 2:
            raise TimingError("path has zero length: every waypoint repeats the first")
    return q


def densify(
    q: np.ndarray,
    max_segment: float,
    corner_step: float | None = None,
    mask: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Insert points on segments longer than ``max_segment`` (or flagged in ``mask``), graded to their ends.

    On such a segment, points are placed at distances corner_step, 2·corner_step, 4·corner_step, … from
    each end (while below max_segment and half the segment), and the middle is split evenly into pieces
    ≤ max_segment. A spline through the result turns within ~corner_step of each corner, so it stays
    close to the polyline there, while segments ≤ max_segment (smooth paths) are left untouched, so the
    spline does not acquire kinks.

    Args:
        q: (N, dof) waypoints.
        max_segment: Longest spacing of the result (joint-space Euclidean).
        corner_step: First spacing next to a waypoint; default max_segment / 12.
        mask: Per segment, densify it even when it is not longer than max_segment.

    Returns:
        (dense points (M, dof), index into the dense array of each original waypoint).
    """
    if not max_segment > 0:
        raise TimingError(f"max_segment must be > 0, got {max_segment}")
    h0 = max_segment / 12.0 if corner_step is None else float(corner_step)
    if not 0 < h0 <= max_segment:
        raise TimingError(f"corner_step must be in (0, max_segment], got {corner_step}")
    steps = np.linalg.norm(np.diff(q, axis=0), axis=1)
    out = [q[:1]]
    orig_idx = [0]
    forced = np.zeros(len(steps), bool) if mask is None else np.asarray(mask, bool)
    for k, length in enumerate(steps):
        if length <= max_segment and not forced[k]:
            dists = np.array([length])
        else:
            near = []
            d = h0
            limit = min(max_segment, length / 2.0) * 0.999
            while d < limit:
                near.append(d)
                d *= 2.0
            near_arr = np.array(near)
            a = near_arr[-1] if near_arr.size else 0.0
            middle = length - 2.0 * a
            m = max(1, int(np.ceil(middle / max_segment)))
            mids = a + np.arange(1, m) * middle / m
            dists = np.concatenate([near_arr, mids, length - near_arr[::-1], [length]])
        frac = (dists / length)[:, None]
        out.append(q[k] + frac * (q[k + 1] - q[k]))
        orig_idx.append(orig_idx[-1] + len(dists))
    dense = np.vstack(out)
    dense[-1] = q[-1]
    return dense, np.array(orig_idx)


def simplify(q: np.ndarray, tol: float) -> np.ndarray:
    """Ramer–Douglas–Peucker in joint space: indices of the waypoints to keep.

    Every dropped waypoint lies within ``tol`` (Euclidean) of the segment joining the kept waypoints
    around it; the first and last are always kept. Vectorised by level: each pass splits every
    interval at its farthest interior point if that is farther than ``tol``.
    """
    n = len(q)
    keep = np.zeros(n, bool)
    keep[[0, n - 1]] = True
    idx = np.arange(n)
    while n > 2:
        k = np.flatnonzero(keep)
        seg = np.minimum(np.searchsorted(k, idx, side="right") - 1, len(k) - 2)
        a, b = k[seg], k[seg + 1]
        interior = (idx > a) & (idx < b)
        if not interior.any():
            break
        d = q[b] - q[a]
        rel = q - q[a]
        ll = (d * d).sum(axis=1)
        u = np.clip((rel * d).sum(axis=1) / np.where(ll > 0, ll, 1.0), 0.0, 1.0) * (ll > 0)
        dist = np.linalg.norm(rel - u[:, None] * d, axis=1)
        dist[~interior] = -1.0
        order = np.lexsort((-dist, seg))  # per interval, farthest point first (lowest index on ties)
        first = np.ones(n, bool)
        first[1:] = seg[order][1:] != seg[order][:-1]
        cand = order[first]
        split = cand[dist[cand] > tol]
        if split.size == 0:
            break
        keep[split] = True
    return np.flatnonzero(keep)


def _plain_densify(q: np.ndarray, spacing: float) -> np.ndarray:
    """Points every ≤ spacing along the polyline (for distance measurement), vectorised."""
    steps = np.linalg.norm(np.diff(q, axis=0), axis=1)
    pieces = np.maximum(1, np.ceil(steps / spacing).astype(int))
    seg = np.repeat(np.arange(len(pieces)), pieces)
    within = np.arange(len(seg)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    frac = ((within + 1) / pieces[seg])[:, None]
    return np.vstack([q[:1], q[seg] + frac * (q[seg + 1] - q[seg])])


class GeometricPath:
    """A validated waypoint polyline and the spline the timing backends follow.

    Args:
        waypoints: (N, dof) array, already validated (see :func:`validate_waypoints`).
        joint_names: Column names.
        max_segment: Densification step (joint-space Euclidean).
        corner_step: First densification step next to a waypoint.
        spline_tolerance: If set, segments are densified further (graded, see :func:`densify`) until
            the chord spline stays within this distance of the polyline (measured on 8 samples per
            spline interval); None skips that fitting.
        lower / upper: Position limits (per column); if given, segments where the spline overshoots
            them by more than ``position_tolerance`` are densified too (a path that runs into a joint
            limit, as planners clamp, would otherwise ring past it).
        position_tolerance: Largest overshoot of the position limits the fitting accepts.
        simplify_tolerance: Before splining, drop waypoints the simplified polyline passes within
            this distance of (:func:`simplify`); default a quarter of ``spline_tolerance``. A spline
            through every waypoint of a noisy path (IK jitter along a closed-chain continuation) has
            huge second and third derivatives, i.e. needless accelerations and jerks.

    Attributes:
        waypoints: The given (collision-checked) waypoints; distances are measured to their polyline.
        kept: Indices of the waypoints the spline interpolates.
        knots: Those waypoints.
        dense: The densified knots the spline passes through.
    """

    def __init__(
        self,
        waypoints: np.ndarray,
        joint_names: Sequence[str],
        max_segment: float = 0.25,
        corner_step: float = 0.02,
        spline_tolerance: float | None = 0.005,
        simplify_tolerance: float | None = None,
        lower: np.ndarray | None = None,
        upper: np.ndarray | None = None,
        position_tolerance: float = 5e-5,
    ):
        self.waypoints = np.asarray(waypoints, dtype=float)
        self.joint_names = tuple(joint_names)
        self.max_segment = float(max_segment)
        self.corner_step = min(float(corner_step), self.max_segment)
        self.length = float(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1).sum())
        self._kdtree = None
        self._kd_spacing = None
        self._chord_spline = None
        self.spline_deviation: float | None = None
        self.limit_overshoot: float | None = None
        self._lower = None if lower is None else np.asarray(lower, float)
        self._upper = None if upper is None else np.asarray(upper, float)
        self._position_tolerance = float(position_tolerance)
        if simplify_tolerance is None and spline_tolerance is not None:
            simplify_tolerance = 0.25 * float(spline_tolerance)
        if simplify_tolerance:
            self.kept = simplify(self.waypoints, float(simplify_tolerance))
        else:
            self.kept = np.arange(len(self.waypoints))
        self.knots = self.waypoints[self.kept]
        steps = np.linalg.norm(np.diff(self.knots, axis=0), axis=1)
        self.mask = np.zeros(len(steps), bool) if spline_tolerance is not None else steps > self.max_segment
        self.dense, self.waypoint_index = densify(self.knots, self.max_segment, self.corner_step, self.mask)
        if spline_tolerance is not None:
            self._fit_to_polyline(float(spline_tolerance))

    def _fit_to_polyline(self, tol: float, max_rounds: int = 8) -> None:
        """Densify the segments where the chord spline strays more than ``tol`` from the polyline.

        Each round flags the waypoint segments (and their neighbours) whose spline piece deviates; new
        flags are densified, and once no new segment can be flagged the corner step is halved.
        """
        n_seg = len(self.knots) - 1
        for _ in range(max_rounds):
            spl = self._make_chord_spline(self.dense)
            ss = spl.ss_waypoints
            per = 16
            samples = (ss[:-1, None] + np.linspace(0.0, 1.0, per + 1)[None, 1:] * np.diff(ss)[:, None]).ravel()
            values = spl(samples)
            interval = np.repeat(np.arange(len(ss) - 1), per)
            knot_seg = np.clip(np.searchsorted(self.waypoint_index, interval, side="right") - 1, 0, n_seg - 1)
            dist = self._windowed_distance(values, knot_seg)
            self.spline_deviation = float(dist.max())
            bad_samples = dist > tol
            if self._lower is not None and self._upper is not None:
                over = np.maximum(self._lower - values, values - self._upper).max(axis=1)
                self.limit_overshoot = float(max(over.max(), 0.0))
                bad_samples |= over > self._position_tolerance
            if not bad_samples.any():
                self._chord_spline = spl
                return
            seg = np.clip(np.searchsorted(ss[self.waypoint_index], samples[bad_samples], side="right") - 1,
                          0, n_seg - 1)
            flag = np.zeros(n_seg, bool)
            flag[seg] = True
            flag[1:] |= flag[:-1].copy()
            flag[:-1] |= flag[1:].copy()
            if (flag & ~self.mask).any():
                self.mask |= flag
            else:
                self.corner_step *= 0.5
            self.dense, self.waypoint_index = densify(
                self.knots, self.max_segment, self.corner_step, self.mask
            )
        self._chord_spline = self._make_chord_spline(self.dense)

    def _windowed_distance(self, values: np.ndarray, knot_seg: np.ndarray) -> np.ndarray:
        """Exact distance from each spline sample to the original segments around its knot segment.

        A sample on the spline between kept knots i and i+1 is compared with the original polyline
        from one segment before waypoint ``kept[i]`` to one after ``kept[i+1]``; the minimum over
        that window is at least the distance to the whole polyline (conservative).
        """
        w = self.waypoints
        lo = np.maximum(self.kept[:-1] - 1, 0)
        hi = np.minimum(self.kept[1:] + 1, len(w) - 1)  # segments lo .. hi-1
        width = hi - lo
        out = np.empty(len(values))
        narrow = width[knot_seg] <= 64
        groups = [(np.flatnonzero(narrow), int(width[knot_seg[narrow]].max(initial=1)))]
        groups += [(np.flatnonzero(~narrow & (knot_seg == i)), int(width[i]))
                   for i in np.unique(knot_seg[~narrow])]
        for rows, cols in groups:
            if rows.size == 0:
                continue
            ks = knot_seg[rows]
            idx = np.minimum(lo[ks][:, None] + np.arange(cols)[None, :], (hi[ks] - 1)[:, None])
            p0 = w[idx]
            d = w[idx + 1] - p0
            rel = values[rows][:, None, :] - p0
            ll = np.maximum((d * d).sum(axis=2), 1e-300)
            u = np.clip((rel * d).sum(axis=2) / ll, 0.0, 1.0)
            out[rows] = np.linalg.norm(rel - u[..., None] * d, axis=2).min(axis=1)
        return out

    @staticmethod
    def _make_chord_spline(dense: np.ndarray):
        import toppra as ta  # heavy import kept local

        ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
        return ta.SplineInterpolator(ss, dense)

    @property
    def dof(self) -> int:
        return self.waypoints.shape[1]

    def spline(self, parameterisation: str = "chord", refine: float = 1.0):
        """A ``toppra.SplineInterpolator`` through the densified points.

        Args:
            parameterisation: ``"chord"`` — path parameter = cumulative chord length of the dense points
                (|q'(s)| ≈ 1, well conditioned); ``"uniform"`` — parameter = dense point index / (M - 1).
            refine: Densify with both steps multiplied by this factor (< 1: finer, for retries).
        """
        import toppra as ta  # heavy import kept local

        if refine == 1.0:
            dense = self.dense
            if parameterisation == "chord" and self._chord_spline is not None:
                return self._chord_spline
        else:
            dense = densify(self.knots, self.max_segment * refine, self.corner_step * refine, self.mask)[0]
        if parameterisation == "chord":
            ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
        elif parameterisation == "uniform":
            ss = np.linspace(0.0, 1.0, len(dense))
        else:
            raise TimingError(f"unknown path parameterisation {parameterisation!r} (chord | uniform)")
        return ta.SplineInterpolator(ss, dense)

    def distance_to_polyline(self, points: np.ndarray, spacing: float) -> np.ndarray:
        """Upper bound on each point's Euclidean joint-space distance to the waypoint polyline.

        The polyline is sampled every ``spacing`` (at most; a finer sampling already built is reused);
        the distance to the nearest sample is at least the true distance and at most the true
        distance + spacing / 2.
        """
        from scipy.spatial import cKDTree

        if self._kdtree is None or self._kd_spacing > spacing:
            samples = _plain_densify(self.waypoints, spacing)
            self._kdtree = cKDTree(samples)
            self._kd_spacing = spacing
        dist, _ = self._kdtree.query(np.atleast_2d(points))
        return dist
