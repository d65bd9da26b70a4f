"""The one entry point: waypoints in, a verified timed trajectory out."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from vkc_up.errors import TimingError
from vkc_up.timing.limits import JointLimits, LimitArrays
from vkc_up.timing.path import GeometricPath, PathOptions, validate_waypoints
from vkc_up.timing.ruckig_backend import RuckigOptions, parameterize_ruckig
from vkc_up.timing.toppra_backend import ToppraOptions, parameterize_toppra
from vkc_up.timing.trajectory import Trajectory
from vkc_up.timing.verify import VerificationOptions, verify

METHODS = ("toppra", "ruckig")

#: The control rate of timed trajectories, Hz: the library's and the pipeline's one default.
DEFAULT_RATE_HZ = 50.0


def parameterize(
    path: np.ndarray | Sequence[Sequence[float]],
    joint_names: Sequence[str],
    limits: Mapping[str, JointLimits],
    method: str = "toppra",
    rate_hz: float = DEFAULT_RATE_HZ,
    *,
    path_options: PathOptions | None = None,
    toppra_options: ToppraOptions | None = None,
    ruckig_options: RuckigOptions | None = None,
    verify_options: VerificationOptions | None = None,
    closed_chain: Callable[[dict[str, float]], float] | None = None,
) -> Trajectory:
    """Time-parameterise a collision-checked joint path and verify the result.

    Args:
        path: Waypoints (N, dof), columns in ``joint_names`` order (any VKC: base joints included).
        joint_names: Joint names of the columns.
        limits: Joint name -> :class:`JointLimits` (see :func:`vkc_up.timing.build_limits`); must cover
            every joint name (extra entries are ignored).
        method: ``"toppra"`` (time-optimal, velocity + acceleration limits) or ``"ruckig"``
            (jerk-limited, following a TOPPRA reference).
        rate_hz: Control rate of the returned samples (default :data:`DEFAULT_RATE_HZ`, 50 Hz).
        path_options: Waypoint validation and densification.
        toppra_options / ruckig_options: Backend options.
        verify_options: Tolerances of the verification every trajectory passes.
        closed_chain: Optional q-by-name -> grasp error callable checked along the trajectory.

    Returns:
        The :class:`Trajectory`, starting and ending at rest, with ``report`` set to its passing
        :class:`~vkc_up.timing.verify.VerificationReport`.

    Raises:
        TimingError: Bad input (names the joint or waypoint index), or no attempt produced a trajectory
            that passes verification.
    """
    if method not in METHODS:
        raise TimingError(f"unknown timing method {method!r}; choose one of {list(METHODS)}")
    try:
        rate = float(rate_hz)
    except (TypeError, ValueError):
        raise TimingError(f"rate_hz must be a number, got {rate_hz!r}") from None
    if not math.isfinite(rate) or rate <= 0:
        raise TimingError(f"rate_hz must be finite and > 0, got {rate_hz!r}")
    popts = path_options if path_options is not None else PathOptions()
    q = validate_waypoints(path, joint_names, limits, popts)
    lim = LimitArrays.of(joint_names, limits)
    vopts = verify_options if verify_options is not None else VerificationOptions()
    spline_tol = popts.spline_tolerance if popts.spline_tolerance is not None else 0.25 * vopts.path_tolerance
    gp = GeometricPath(
        q, joint_names, popts.max_segment, popts.corner_step, spline_tol,
        lower=lim.lower, upper=lim.upper, position_tolerance=0.5 * vopts.position_tol,
    )

    def accept(traj: Trajectory):
        return verify(traj, limits, gp, options=vopts)

    if method == "toppra":
        traj = parameterize_toppra(gp, lim, rate, toppra_options, accept)
    else:
        traj = parameterize_ruckig(gp, lim, rate, ruckig_options, accept)
    if closed_chain is not None:
        report = verify(traj, limits, gp, options=vopts, closed_chain=closed_chain)
        traj.report = report
        report.raise_if_failed(f"{method} trajectory")
    return traj
