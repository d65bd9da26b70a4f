"""An oracle for timed trajectories that shares nothing with ``vkc_up.timing.verify``.

``parameterize`` returns only trajectories its own ``verify`` passed, so ``traj.report.ok`` restates the
code. :func:`assert_within_limits` checks the returned samples themselves, from first principles:

* the sample times start at 0 and step by ``1 / rate_hz`` (the last step may be shorter);
* positions stay inside the joint intervals;
* velocity: a position difference over a step is the mean velocity on it, so
  ``|Δq| / Δt ≤ v_max`` (mean value theorem), whatever the reported ``qd`` says;
* the reported velocity is the derivative of the positions: with ``|q̈| ≤ a_max`` the trapezoid rule
  errs by at most ``a_max Δt² / 4`` on a step, so ``|Δq - Δt (q̇ᵢ + q̇ᵢ₊₁) / 2| ≤ a_max Δt² / 4``;
* acceleration: ``|Δq̇| / Δt ≤ a_max``, and for jerk-limited trajectories ``|Δq̈| / Δt ≤ j_max``;
* rest at both ends, the first and last samples on the first and last waypoints, and (given the
  path) every sample within ``path_tolerance`` of the waypoint polyline.

Tolerances are loose enough for floating point and tight enough that a trajectory played twice as fast
fails (tests/timing/test_limit_oracle.py).
"""

from __future__ import annotations

import numpy as np

REL = 1e-3  # relative slack on each limit
ABS = 1e-7  # absolute slack (rad, rad/s, ...)


def _bound(values: np.ndarray, limit: np.ndarray, what: str, names) -> None:
    worst = np.abs(values) - (limit * (1 + REL) + ABS)
    if worst.size and worst.max() > 0:
        i, j = np.unravel_index(int(np.argmax(worst)), worst.shape)
        raise AssertionError(f"{what} of joint {names[j]} at step {i}: |{values[i, j]:.6g}| > limit "
                             f"{limit[j]:.6g}")


def _polyline_distance(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Euclidean distance of each point to the polyline through ``path``'s rows."""
    a, b = path[:-1], path[1:]
    d = b - a
    len2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    best = np.full(len(points), np.inf)
    for start in range(0, len(points), 512):
        p = points[start:start + 512, None, :]
        s = np.clip(np.einsum("pkj,kj->pk", p - a, d) / len2, 0.0, 1.0)
        gap = np.linalg.norm(p - (a + s[..., None] * d), axis=2)
        best[start:start + 512] = gap.min(axis=1)
    return best


def assert_within_limits(traj, limits, path=None, *, path_tolerance: float = 0.02) -> None:
    """Raise AssertionError, naming the joint and sample, if ``traj``'s samples break ``limits``.

    Args:
        traj: a :class:`vkc_up.timing.Trajectory` (``t``, ``q``, ``qd``, ``qdd``, ``qddd``, ``rate_hz``).
        limits: joint name -> :class:`vkc_up.timing.JointLimits`.
        path: the waypoints (N, dof) it was timed from, or None.
        path_tolerance: largest joint-space distance of a sample from the waypoint polyline.
    """
    names = list(traj.joint_names)
    t, q, qd, qdd = (np.asarray(x, dtype=float) for x in (traj.t, traj.q, traj.qd, traj.qdd))
    m = len(t)
    if m == 1:  # a path that does not move: one sample, at rest
        assert np.all(qd == 0) and np.all(qdd == 0) and t[0] == 0.0, (t, qd)
        if path is not None:
            assert np.abs(np.asarray(path, float) - q[0]).max() <= 1e-9
        return
    assert m >= 2 and q.shape == qd.shape == qdd.shape == (m, len(names)), (m, q.shape)
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))
    step = 1.0 / traj.rate_hz
    dt = np.diff(t)
    assert t[0] == 0.0, t[0]
    assert np.allclose(dt[:-1], step, rtol=1e-9, atol=1e-12), f"sample spacing {dt[:3]} is not 1/{traj.rate_hz:g}"
    assert 0.0 < dt[-1] <= step * (1 + 1e-9), f"last step {dt[-1]} outside (0, {step}]"

    lo = np.array([limits[n].lower for n in names])
    hi = np.array([limits[n].upper for n in names])
    vmax = np.array([limits[n].velocity for n in names])
    amax = np.array([limits[n].acceleration for n in names])
    below, above = lo - q, q - hi
    tol = 1e-4 + ABS
    assert below.max() <= tol and above.max() <= tol, "a position leaves its joint interval"

    dq, step_t = np.diff(q, axis=0), dt[:, None]
    _bound(dq / step_t, vmax, "mean velocity Δq/Δt", names)
    _bound(qd, vmax, "velocity", names)
    trapezoid = dq - step_t * (qd[:-1] + qd[1:]) / 2
    _bound(trapezoid, amax * step_t[0, 0] ** 2 / 4, "position not the integral of velocity (trapezoid error)", names)
    _bound(np.diff(qd, axis=0) / step_t, amax, "acceleration Δq̇/Δt", names)
    if traj.qddd is not None:
        jmax = np.array([limits[n].jerk for n in names])
        _bound(np.diff(qdd, axis=0) / step_t, jmax, "jerk Δq̈/Δt", names)

    assert np.abs(qd[0]).max() <= 1e-6 and np.abs(qd[-1]).max() <= 1e-6, "not at rest at both ends"
    if path is not None:
        path = np.asarray(path, dtype=float)
        assert np.allclose(q[0], path[0], atol=1e-4) and np.allclose(q[-1], path[-1], atol=1e-4), \
            "the trajectory does not start and end on the path's ends"
        far = _polyline_distance(q, path)
        assert far.max() <= path_tolerance + 1e-6, f"sample {int(np.argmax(far))} is {far.max():.4g} off the path"
