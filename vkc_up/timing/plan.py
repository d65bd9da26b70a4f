"""Time every action of an executed plan: motion results in, labelled timed segments out.

:func:`time_actions` takes the per-action results of the motion side (anything with ``action``,
``success``, ``joint_names``, ``path`` and, optionally, ``state_after.held`` — e.g.
:class:`vkc_up.motion.results.ActionResult`) and returns one :class:`~vkc_up.timing.TimedSegment` per
action, ready for :func:`~vkc_up.timing.write_trajectory` and :func:`~vkc_up.timing.replay`.

* Which objects are attached *during* action k: those held before it, i.e. ``state_after.held`` of
  action k-1 (``initial_attached`` for the first). A pick's path runs before its attach; a place's
  path carries the object.
* Repeated consecutive waypoints are dropped here (``PathOptions(on_repeated="drop")``), since plans
  are stitched from pieces; an action whose path does not move at all becomes a one-sample,
  zero-duration segment at rest.
* Errors name the action: ``TimingError("(place-vkc drawer0 drawer0_opened vkc): …")``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from vkc_up.errors import TimingError
from vkc_up.timing.export import TimedSegment
from vkc_up.timing.limits import JointLimits
from vkc_up.timing.parameterize import DEFAULT_RATE_HZ, parameterize
from vkc_up.timing.path import PathOptions
from vkc_up.timing.trajectory import Trajectory
from vkc_up.timing.verify import VerificationReport

LimitsSource = Mapping[str, JointLimits] | Callable[[Any], Mapping[str, JointLimits]]


def stationary(q: np.ndarray, joint_names: Sequence[str], rate_hz: float, method: str) -> Trajectory:
    """A zero-duration trajectory at rest at ``q`` (for an action that does not move)."""
    q = np.asarray(q, float).reshape(1, -1)
    zeros = np.zeros_like(q)

    def evaluate(t):
        n = len(np.atleast_1d(t))
        z = np.zeros((n, q.shape[1]))
        return np.repeat(q, n, axis=0), z, z, (z if method == "ruckig" else None)

    report = VerificationReport(ok=True, samples=1, check_rate_hz=0.0)
    return Trajectory(tuple(joint_names), np.zeros(1), q, zeros, zeros.copy(),
                      zeros.copy() if method == "ruckig" else None, method, float(rate_hz), evaluate,
                      info={"stationary": True}, report=report)


def time_actions(
    results: Sequence[Any],
    limits: LimitsSource,
    *,
    method: str = "toppra",
    rate_hz: float = DEFAULT_RATE_HZ,
    initial_attached: Sequence[str] = (),
    path_options: PathOptions | None = None,
    closed_chain: Callable[[Any], Callable[[dict[str, float]], float] | None] | None = None,
    **kwargs: Any,
) -> list[TimedSegment]:
    """Time-parameterise each action's path.

    Args:
        results: Motion results in plan order (see the module docstring).
        limits: Joint name -> limits covering every action's joints, or a callable result -> limits.
        method: ``"toppra"`` or ``"ruckig"``.
        rate_hz: Control rate.
        initial_attached: Objects attached before the first action.
        path_options: Defaults to ``PathOptions(on_repeated="drop")``.
        closed_chain: Optional callable result -> grasp-error callable (or None) for that action.
        **kwargs: Passed on to :func:`~vkc_up.timing.parameterize` (backend / verification options).

    Returns:
        One :class:`TimedSegment` per action.

    Raises:
        TimingError: An action failed or has no path, or its path cannot be timed; names the action.
    """
    popts = path_options if path_options is not None else PathOptions(on_repeated="drop")
    attached = tuple(initial_attached)
    out: list[TimedSegment] = []
    for k, res in enumerate(results):
        label = getattr(res, "action", None) or f"action {k}"
        if not getattr(res, "success", True) or getattr(res, "path", None) is None:
            raise TimingError(f"{label}: the motion result has no path to time"
                              f" ({getattr(res, 'reason', '') or 'unsuccessful'})")
        names = list(res.joint_names)
        path = np.asarray(res.path, float)
        lim = limits(res) if callable(limits) else limits
        hook = closed_chain(res) if closed_chain is not None else None
        try:
            if path.ndim == 2 and len(path) >= 1 and np.all(
                np.linalg.norm(path - path[0], axis=1) < popts.repeat_tolerance
            ):
                traj = stationary(path[0], names, rate_hz, method)
            else:
                traj = parameterize(path, names, lim, method=method, rate_hz=rate_hz,
                                    path_options=popts, closed_chain=hook, **kwargs)
        except TimingError as exc:
            raise TimingError(f"{label}: {exc}") from None
        out.append(TimedSegment(label, traj, attached))
        after = getattr(res, "state_after", None)
        if after is not None and getattr(after, "held", None) is not None:
            attached = tuple(after.held)
    return out
