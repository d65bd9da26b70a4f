"""Time-optimal path parameterisation with TOPPRA (reachability analysis, toppra 0.6).

The geometric path q(s) is the cubic spline of :class:`~vkc_up.timing.path.GeometricPath`. TOPPRA finds
the fastest path velocity ṡ(s) on a grid s_0 < … < s_N subject to, at every gridpoint,

    |q'(s) ṡ| ≤ v_max · velocity_scale,    |q'(s) s̈ + q''(s) ṡ²| ≤ a_max · acceleration_scale,

with ṡ = 0 at both ends (rest to rest). Between gridpoints the path acceleration s̈ is constant
(toppra's ``ParametrizeConstAccel``): this module evaluates that representation itself, vectorised,
with the same formulas — s(t) piecewise quadratic, q̇ = q'(s) ṡ, q̈ = q'(s) s̈ + q''(s) ṡ². The scales
(default 0.98) leave room for what happens between gridpoints; verification at 1 kHz decides.

The time axis is then stretched by f = ceil(T · rate) / (T · rate) ≥ 1 so the trajectory ends exactly on
a sample of the control rate; stretching divides velocities by f and accelerations by f², so limits
still hold.

Failures ("controllable set is empty", a failed forward pass, a grid that toppra cannot propose, or a
result that fails verification between gridpoints) move on to the next :class:`ToppraAttempt`: by
default a 10× stricter grid-error target with at least 2 pieces per knot, then a different path
parameterisation (uniform index) on a 2× finer densification. Only when every attempt fails is a
TimingError raised, listing each attempt's outcome.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from vkc_up.errors import TimingError
from vkc_up.timing.limits import LimitArrays
from vkc_up.timing.path import GeometricPath
from vkc_up.timing.trajectory import Trajectory, uniform_times

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class ToppraAttempt:
    """One way of posing the TOPPRA problem.

    The grid always contains every knot of the path spline. Each knot interval [s_k, s_k+1] is split
    into n_k pieces so that 0.5 · max|q''| · (Δs / n_k)² ≤ ``grid_error`` (toppra's own grid criterion,
    evaluated on the spline's knots; q'' is linear between knots), with ``min_subdivisions`` ≤ n_k ≤
    ``max_subdivisions``.

    Attributes:
        parameterisation: ``"chord"`` (cumulative chord length) or ``"uniform"`` (dense point index).
        grid_error: Interpolation error target of the grid (path-parameter units).
        min_subdivisions: Fewest pieces per knot interval.
        max_subdivisions: Most pieces per knot interval.
        gridpoints: If set, use exactly this many uniformly spaced gridpoints instead (for experiments).
        refine: Densify the polyline with steps times this factor (< 1: finer).
        min_gridpoints: At least about this many gridpoints in all (intervals split in proportion
            to their length), so a straight two-waypoint path still gets a grid.
        corner_subdivisions: An interval across which q'' changes by its whole size gets at least
            this many pieces (the count scales with the relative change, up to twice this).
    """

    parameterisation: str = "chord"
    grid_error: float = 1e-3
    min_subdivisions: int = 1
    max_subdivisions: int = 32
    gridpoints: int | None = None
    refine: float = 1.0
    min_gridpoints: int = 50
    corner_subdivisions: int = 8

    def describe(self) -> str:
        if self.gridpoints is not None:
            return f"{self.parameterisation}, {self.gridpoints} uniform gridpoints"
        return (f"{self.parameterisation}, grid error {self.grid_error:g}, "
                f"{self.min_subdivisions}-{self.max_subdivisions} pieces per knot, refine {self.refine:g}")


def _default_attempts() -> tuple[ToppraAttempt, ...]:
    return (
        ToppraAttempt("chord", 1e-3, 1),
        ToppraAttempt("chord", 1e-4, 2, 64, corner_subdivisions=24),
        ToppraAttempt("uniform", 1e-5, 4, 64, refine=0.5, corner_subdivisions=32),
    )


@dataclass(frozen=True)
class ToppraOptions:
    """Options of the TOPPRA backend.

    Attributes:
        velocity_scale: Fraction of each velocity limit TOPPRA may use at gridpoints.
        acceleration_scale: Fraction of each acceleration limit TOPPRA may use at gridpoints.
        attempts: Tried in order until one succeeds and verifies.
    """

    velocity_scale: float = 0.98
    acceleration_scale: float = 0.98
    attempts: tuple[ToppraAttempt, ...] = field(default_factory=_default_attempts)


def make_grid(path, attempt: ToppraAttempt) -> np.ndarray:
    """Gridpoints for ``path`` per ``attempt`` (see :class:`ToppraAttempt`)."""
    s0, s1 = (float(x) for x in path.path_interval)
    if attempt.gridpoints is not None:
        return np.linspace(s0, s1, max(2, int(attempt.gridpoints)))
    knots = np.asarray(path.ss_waypoints, float)
    ds = np.diff(knots)
    d2 = path(knots, 2)
    mag = np.abs(d2).max(axis=1)
    curv = np.maximum(mag[:-1], mag[1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        n = np.ceil(ds * np.sqrt(0.5 * curv / attempt.grid_error))
        # where q'' changes a lot across an interval (tight corners), TOPPRA's gridpoint constraints
        # miss the acceleration in between: split in proportion to the relative change
        rel = np.abs(np.diff(d2, axis=0)).max(axis=1) / np.maximum(curv, 1e-12)
    n = np.maximum(np.nan_to_num(n, nan=1.0, posinf=attempt.max_subdivisions),
                   np.ceil(np.nan_to_num(rel) * attempt.corner_subdivisions))
    n = np.clip(n, attempt.min_subdivisions, attempt.max_subdivisions)
    n = np.maximum(n, np.ceil(attempt.min_gridpoints * ds / (s1 - s0))).astype(int)
    seg = np.repeat(np.arange(len(ds)), n)
    within = np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n)
    return np.concatenate([knots[seg] + ds[seg] * within / n[seg], knots[-1:]])


@dataclass
class ToppraSolution:
    """Raw TOPPRA output: the spline path, its gridpoints and path velocities."""

    path: object  # toppra.SplineInterpolator
    gridpoints: np.ndarray
    sd: np.ndarray
    attempt: ToppraAttempt


class ConstAccelEvaluator:
    """Evaluate TOPPRA's constant-path-acceleration parameterisation at any time (vectorised).

    Args:
        path: The spline q(s).
        gridpoints: s_0 … s_N.
        sd: ṡ at the gridpoints.
        time_scale: Stretch factor f ≥ 1 (the trajectory at time t is the raw one at t / f).
    """

    def __init__(self, path, gridpoints: np.ndarray, sd: np.ndarray, time_scale: float = 1.0):
        self.path = path
        self.ss = np.asarray(gridpoints, float)
        self.sd = np.asarray(sd, float)
        ds = np.diff(self.ss)
        self.us = 0.5 * (self.sd[1:] ** 2 - self.sd[:-1] ** 2) / ds
        self.ts = np.concatenate([[0.0], np.cumsum(2.0 * ds / (self.sd[:-1] + self.sd[1:]))])
        self.f = float(time_scale)

    @property
    def raw_duration(self) -> float:
        return float(self.ts[-1])

    def path_parameter(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ṡ, s̈) of the *raw* (unstretched) parameterisation at raw times ``t``."""
        t = np.clip(np.asarray(t, float), 0.0, self.ts[-1])
        idx = np.clip(np.searchsorted(self.ts, t, side="right") - 1, 0, len(self.us) - 1)
        dt = t - self.ts[idx]
        u = self.us[idx]
        v = self.sd[idx] + u * dt
        s = self.ss[idx] + self.sd[idx] * dt + 0.5 * u * dt**2
        return np.clip(s, self.ss[0], self.ss[-1]), np.maximum(v, 0.0), u

    def __call__(self, t: np.ndarray):
        s, v, u = self.path_parameter(np.asarray(t, float) / self.f)
        d1 = self.path(s, 1)
        q = self.path(s)
        qd = d1 * (v / self.f)[:, None]
        qdd = (self.path(s, 2) * (v**2)[:, None] + d1 * u[:, None]) / self.f**2
        return q, qd, qdd, None


def _velocity_constraint(vmax: np.ndarray, jerk_budget: np.ndarray | None, hold_time: float = 0.0):
    """toppra's joint velocity constraint, optionally capped for a jerk budget.

    With ``jerk_budget`` (per joint), the path velocity is also capped where the path's third
    derivative is large: |q‴(s)| ṡ³ ≤ jerk_budget, i.e. ṡ ≤ min_j (jerk_budget_j / |q‴_j(s)|)^(1/3).
    That term of the joint jerk (q⃛ = q' s⃛ + 3 q'' ṡ s̈ + q‴ ṡ³) does not shrink with smoothing in time,
    so sharp corners need it to be slow enough for a jerk-limited follower. Each cap is held over the
    path distance travelled at that speed in ``hold_time`` on both sides, so that a reference smoothed
    over a window ≤ hold_time does not average faster neighbours into the corner.
    """
    import toppra.constraint as constraint

    if jerk_budget is None:
        return constraint.JointVelocityConstraint(np.column_stack([-vmax, vmax]))

    class _JerkCappedVelocity(constraint.JointVelocityConstraint):
        def compute_constraint_params(self, path, gridpoints):
            out = list(super().compute_constraint_params(path, gridpoints))
            xbound = out[-1]
            eps = 1e-9 * max(1.0, float(gridpoints[-1] - gridpoints[0]))
            left = np.abs(path.cspl(np.maximum(gridpoints - eps, gridpoints[0]), 3))
            right = np.abs(path.cspl(np.minimum(gridpoints + eps, gridpoints[-1]), 3))
            d3 = np.maximum(left, right)
            with np.errstate(divide="ignore"):
                cap = np.min(np.cbrt(jerk_budget[None, :] / d3), axis=1)
            if hold_time > 0.0:
                held = cap.copy()
                g = np.asarray(gridpoints, float)
                lo = np.searchsorted(g, g - hold_time * cap, side="left")
                hi = np.searchsorted(g, g + hold_time * cap, side="right")
                for i in np.flatnonzero(np.isfinite(cap)):
                    np.minimum(held[lo[i] : hi[i]], cap[i], out=held[lo[i] : hi[i]])
                cap = held
            xbound[:, 1] = np.minimum(xbound[:, 1], cap**2)
            out[-1] = xbound
            return tuple(out)

    return _JerkCappedVelocity(np.column_stack([-vmax, vmax]))


def solve_toppra(
    gp: GeometricPath, lim: LimitArrays, attempt: ToppraAttempt, options: ToppraOptions,
    velocity_scale: np.ndarray | float, acceleration_scale: np.ndarray | float,
    jerk_budget: np.ndarray | None = None,
    hold_time: float = 0.0,
) -> ToppraSolution:
    """Run TOPPRA once; raise TimingError (with toppra's return code) if it does not parameterise.

    ``jerk_budget`` (per joint, optional) adds the corner velocity cap of :func:`_velocity_constraint`,
    held for ``hold_time``.
    """
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    path = gp.spline(attempt.parameterisation, attempt.refine)
    try:
        grid = make_grid(path, attempt)
        vmax = lim.velocity * velocity_scale
        amax = lim.acceleration * acceleration_scale
        instance = algo.TOPPRA(
            [
                _velocity_constraint(vmax, jerk_budget, hold_time),
                constraint.JointAccelerationConstraint(np.column_stack([-amax, amax])),
            ],
            path,
            gridpoints=grid,
            solver_wrapper="seidel",
            parametrizer="ParametrizeConstAccel",
        )
        instance.compute_parameterization(0.0, 0.0)
    except TimingError:
        raise
    except Exception as exc:  # toppra raises ValueError / ToppraError on bad grids or inputs
        raise TimingError(f"toppra raised {type(exc).__name__}: {exc}") from None
    data = instance.problem_data
    if data.return_code != algo.ParameterizationReturnCode.Ok:
        raise TimingError(f"toppra: {data.return_code.value}")
    sd = np.asarray(data.sd_vec, float)
    if sd.shape[0] != len(grid) or not np.all(np.isfinite(sd)):
        raise TimingError("toppra returned non-finite path velocities")
    sd = np.maximum(sd, 0.0)
    if np.any((sd[:-1] + sd[1:]) <= 0.0):
        raise TimingError("toppra returned a zero path velocity inside the path (infinite duration)")
    return ToppraSolution(path, np.asarray(grid, float), sd, attempt)


def parameterize_toppra(
    gp: GeometricPath,
    lim: LimitArrays,
    rate_hz: float,
    options: ToppraOptions | None = None,
    accept: Callable[[Trajectory], object] | None = None,
) -> Trajectory:
    """Time-optimal trajectory along ``gp`` under velocity and acceleration limits.

    Args:
        gp: The geometric path.
        lim: Limits in ``gp.joint_names`` order.
        rate_hz: Control rate of the returned samples.
        options: Backend options.
        accept: Called on each candidate trajectory; returns a report with ``ok`` and ``violations``
            (verification). A candidate that is not ok counts as a failed attempt.

    Raises:
        TimingError: Every attempt failed; the message lists each attempt and why.
    """
    opts = options if options is not None else ToppraOptions()
    outcomes: list[str] = []
    t_start = time.perf_counter()
    for k, attempt in enumerate(opts.attempts):
        t_solve = time.perf_counter()
        try:
            sol = solve_toppra(gp, lim, attempt, opts, opts.velocity_scale, opts.acceleration_scale)
        except TimingError as exc:
            outcomes.append(f"attempt {k} ({attempt.describe()}): {exc}")
            logger.info("TOPPRA attempt %d failed: %s", k, exc)
            continue
        traj = trajectory_from_solution(sol, gp.joint_names, rate_hz)
        t_verify = time.perf_counter()
        traj.info.update(
            solve_s=t_verify - t_solve,
            attempts=k + 1,
            failed_attempts=list(outcomes),
            gridpoints=len(sol.gridpoints),
            parameterisation=attempt.parameterisation,
            velocity_scale=opts.velocity_scale,
            acceleration_scale=opts.acceleration_scale,
        )
        if accept is not None:
            report = accept(traj)
            if not report.ok:
                outcomes.append(
                    f"attempt {k} ({attempt.describe()}): verification failed: " + "; ".join(report.violations)
                )
                continue
            traj.report = report
        traj.info["verify_s"] = time.perf_counter() - t_verify
        traj.info["compute_s"] = time.perf_counter() - t_start
        return traj
    raise TimingError(
        f"TOPPRA could not parameterise the path ({len(gp.waypoints)} waypoints, joints "
        f"{list(gp.joint_names)}) after {len(opts.attempts)} attempt(s): " + " | ".join(outcomes)
    )


def trajectory_from_solution(sol: ToppraSolution, joint_names, rate_hz: float) -> Trajectory:
    """Sample a TOPPRA solution at ``rate_hz`` after stretching it onto the rate's grid."""
    raw = ConstAccelEvaluator(sol.path, sol.gridpoints, sol.sd)
    n = max(1, math.ceil(raw.raw_duration * rate_hz - 1e-9))
    f = n / (raw.raw_duration * rate_hz)
    ev = ConstAccelEvaluator(sol.path, sol.gridpoints, sol.sd, time_scale=f)
    t = uniform_times(n / rate_hz, rate_hz)
    q, qd, qdd, _ = ev(t)
    return Trajectory(
        joint_names=tuple(joint_names), t=t, q=q, qd=qd, qdd=qdd, qddd=None, method="toppra",
        rate_hz=float(rate_hz), evaluate=ev,
        info={"raw_duration_s": raw.raw_duration, "time_stretch": f},
    )
