"""Verification of a timed trajectory against its limits and its collision-checked path.

Every trajectory :func:`vkc_up.timing.parameterize` returns has passed :func:`verify`. The checks, on the
backend's *continuous* representation resampled at ``check_rate_hz`` (default 1 kHz, plus the end time):

* position within [lower - position_tol, upper + position_tol];
* |velocity|, |acceleration| ≤ limit · (1 + rel_tol) + abs_tol;
* for jerk-limited (Ruckig) trajectories, |jerk| ≤ limit · (1 + rel_tol) + abs_tol, where jerk is the
  exact piecewise-constant jerk of the Ruckig profiles at each sample;
* start and end at rest: |velocity| at t = 0 and t = T ≤ rest_tol (and |acceleration| too for
  jerk-limited trajectories; TOPPRA's piecewise-constant path acceleration starts with a step);
* path deviation: every sample lies within ``path_tolerance`` (Euclidean distance in joint space, rad
  and m mixed, as the motion planner's own state-space distance) of the *waypoint polyline* — the
  straight segments the motion planner collision-checked — so timing cannot cut a corner; the
  distance is measured conservatively (an upper bound, see
  :meth:`~vkc_up.timing.path.GeometricPath.distance_to_polyline`);
* optionally a closed-chain check: a callable ``closed_chain(q: dict[str, float]) -> float`` (e.g. the
  grasp pose error of an articulated object held by the gripper) must stay ≤ ``closed_chain_tolerance``.

Default tolerances: rel_tol 1e-6, abs_tol 1e-9, position_tol 1e-4 (rad or m: a path the planner
clamped to a joint limit is splined, and the spline may graze past the limit by that much at most),
rest_tol 1e-6, path_tolerance 0.02.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vkc_up.errors import TimingError
from vkc_up.timing.limits import JointLimits, LimitArrays
from vkc_up.timing.path import GeometricPath
from vkc_up.timing.trajectory import Trajectory


@dataclass(frozen=True)
class VerificationOptions:
    """Tolerances of :func:`verify` (see the module docstring).

    Attributes:
        check_rate_hz: Resampling rate of the continuous trajectory.
        rel_tol: Relative tolerance on velocity / acceleration / jerk limits.
        abs_tol: Absolute tolerance on velocity / acceleration / jerk limits.
        position_tol: Tolerance on position limits.
        rest_tol: Largest |velocity| and |acceleration| allowed at the start and end.
        path_tolerance: Largest joint-space distance from the waypoint polyline.
        closed_chain_tolerance: Largest value the closed-chain callable may return.
        closed_chain_rate_hz: Rate at which the closed-chain callable is evaluated (it may be slow).
    """

    check_rate_hz: float = 1000.0
    rel_tol: float = 1e-6
    abs_tol: float = 1e-9
    position_tol: float = 1e-4
    rest_tol: float = 1e-6
    path_tolerance: float = 0.02
    closed_chain_tolerance: float = 1e-3
    closed_chain_rate_hz: float = 100.0


@dataclass
class VerificationReport:
    """Outcome of :func:`verify`.

    Attributes:
        ok: True when every check passed.
        samples: Number of time samples checked.
        check_rate_hz: Their rate.
        max_ratio: Kind (``velocity``, ``acceleration``, ``jerk``) -> largest |value| / limit over all
            samples and joints (≤ 1 means within limits).
        worst_joint: Kind -> joint name where that largest ratio occurs.
        max_path_deviation: Largest distance to the waypoint polyline (None if no path was given).
        path_tolerance: The tolerance it was checked against.
        max_closed_chain_error: Largest closed-chain error (None if no callable was given).
        violations: Human-readable descriptions of failed checks (first sample and joint of each).
    """

    ok: bool
    samples: int
    check_rate_hz: float
    max_ratio: dict[str, float] = field(default_factory=dict)
    worst_joint: dict[str, str] = field(default_factory=dict)
    max_path_deviation: float | None = None
    path_tolerance: float | None = None
    max_closed_chain_error: float | None = None
    violations: list[str] = field(default_factory=list)

    def raise_if_failed(self, what: str = "trajectory") -> None:
        """Raise TimingError listing the violations, if any."""
        if not self.ok:
            raise TimingError(f"{what} failed verification: " + "; ".join(self.violations))

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "samples": self.samples,
            "check_rate_hz": self.check_rate_hz,
            "max_ratio": dict(self.max_ratio),
            "worst_joint": dict(self.worst_joint),
            "max_path_deviation": self.max_path_deviation,
            "path_tolerance": self.path_tolerance,
            "max_closed_chain_error": self.max_closed_chain_error,
            "violations": list(self.violations),
        }


def check_times(duration: float, rate_hz: float) -> np.ndarray:
    """0, 1/rate, …, plus the end time."""
    t = np.arange(0.0, duration, 1.0 / rate_hz)
    if t.size == 0 or t[-1] < duration:
        t = np.append(t, duration)
    return t


def verify(
    trajectory: Trajectory,
    limits: Mapping[str, JointLimits],
    path: GeometricPath | np.ndarray | Sequence[Sequence[float]] | None = None,
    *,
    options: VerificationOptions | None = None,
    closed_chain: Callable[[dict[str, float]], float] | None = None,
) -> VerificationReport:
    """Check a trajectory at ``options.check_rate_hz`` against its continuous representation.

    Args:
        trajectory: The trajectory (its ``evaluate`` is resampled).
        limits: Joint name -> limits; must cover ``trajectory.joint_names``.
        path: The collision-checked waypoints (array (N, dof) in the trajectory's joint order, or a
            :class:`GeometricPath`); None skips the path-deviation check.
        options: Tolerances.
        closed_chain: Optional callable q-by-name -> closed-chain (grasp) error.

    Returns:
        A :class:`VerificationReport`; ``ok`` is False if any check failed (this function does not raise
        for violations; call ``report.raise_if_failed()``).

    Raises:
        TimingError: The limits do not cover the joints, or the path has the wrong number of columns.
    """
    opts = options if options is not None else VerificationOptions()
    names = trajectory.joint_names
    lim = LimitArrays.of(names, limits)
    t = check_times(trajectory.duration, opts.check_rate_hz)
    q, qd, qdd, qddd = trajectory.evaluate(t)
    report = VerificationReport(ok=True, samples=len(t), check_rate_hz=opts.check_rate_hz)
    _check_positions(report, names, t, q, lim, opts)
    kinds = [("velocity", qd, lim.velocity), ("acceleration", qdd, lim.acceleration)]
    if qddd is not None:
        kinds.append(("jerk", qddd, lim.jerk))
    for kind, values, bound in kinds:
        _check_rate(report, names, t, kind, values, bound, opts)
    _check_rest(report, qd, qdd, jerk_limited=qddd is not None, opts=opts)
    if path is not None:
        _check_path(report, _as_path(path, names), t, q, opts)
    if closed_chain is not None:
        _check_closed_chain(report, trajectory, closed_chain, opts)
    return report


def _fail(report: VerificationReport, msg: str) -> None:
    report.ok = False
    report.violations.append(msg)


def _check_positions(report, names, t, q, lim: LimitArrays, opts: VerificationOptions) -> None:
    for side, viol, bound in (
        ("below lower", q < lim.lower - opts.position_tol, lim.lower),
        ("above upper", q > lim.upper + opts.position_tol, lim.upper),
    ):
        if viol.any():
            i, j = np.argwhere(viol)[0]
            _fail(report, f"joint '{names[j]}' position {q[i, j]:.6g} {side} limit {bound[j]:.6g} at t={t[i]:.4f}s")


def _check_rate(report, names, t, kind: str, values, bound, opts: VerificationOptions) -> None:
    """Velocity, acceleration or jerk: record the largest ratio to the limit, fail past the tolerance."""
    ratio = np.abs(values) / bound
    i, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    report.max_ratio[kind] = float(ratio[i, j])
    report.worst_joint[kind] = names[j]
    viol = np.abs(values) > bound * (1.0 + opts.rel_tol) + opts.abs_tol
    if viol.any():
        i, j = np.argwhere(viol)[0]
        _fail(
            report,
            f"joint '{names[j]}' {kind} {values[i, j]:.6g} exceeds limit {bound[j]:.6g} at t={t[i]:.4f}s"
            f" ({int(viol.sum())} sample-joint violations)",
        )


def _check_rest(report, qd, qdd, *, jerk_limited: bool, opts: VerificationOptions) -> None:
    for where, k in (("start", 0), ("end", -1)):
        worst = np.abs(qd[k]).max()
        if jerk_limited:  # jerk-limited trajectories also start and end with zero acceleration
            worst = max(worst, np.abs(qdd[k]).max())
        if worst > opts.rest_tol:
            _fail(report, f"trajectory not at rest at its {where} (|qd| or |qdd| = {worst:.3g})")


def _as_path(path, names) -> GeometricPath:
    """The checked path as a :class:`GeometricPath` with one column per trajectory joint."""
    if isinstance(path, GeometricPath):
        gp = path
    else:
        try:
            arr = np.asarray(path, float)
        except (TypeError, ValueError):
            raise TimingError("verify: path is not a numeric (N, dof) array") from None
        if arr.ndim != 2 or len(arr) < 1 or not np.all(np.isfinite(arr)):
            raise TimingError(f"verify: path must be a finite (N, dof) array, got shape {arr.shape}")
        gp = GeometricPath(arr, names, spline_tolerance=None)
    if gp.dof != len(names):
        raise TimingError(f"path has {gp.dof} columns, trajectory has {len(names)} joints")
    return gp


def _check_path(report, gp: GeometricPath, t, q, opts: VerificationOptions) -> None:
    dist = gp.distance_to_polyline(q, spacing=opts.path_tolerance / 20.0)
    report.max_path_deviation = float(dist.max())
    report.path_tolerance = opts.path_tolerance
    if report.max_path_deviation > opts.path_tolerance:
        i = int(np.argmax(dist))
        _fail(
            report,
            f"trajectory leaves the checked path by {report.max_path_deviation:.4g}"
            f" > {opts.path_tolerance:g} at t={t[i]:.4f}s",
        )


def _check_closed_chain(report, trajectory: Trajectory, closed_chain, opts: VerificationOptions) -> None:
    names = trajectory.joint_names
    tc = check_times(trajectory.duration, opts.closed_chain_rate_hz)
    qc = trajectory.evaluate(tc)[0]
    errors = np.array([float(closed_chain(dict(zip(names, row)))) for row in qc])
    report.max_closed_chain_error = float(errors.max())
    if report.max_closed_chain_error > opts.closed_chain_tolerance:
        i = int(np.argmax(errors))
        _fail(
            report,
            f"closed chain opens by {report.max_closed_chain_error:.4g}"
            f" > {opts.closed_chain_tolerance:g} at t={tc[i]:.4f}s",
        )
