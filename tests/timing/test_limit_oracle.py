"""The independent trajectory oracle (``limit_oracle.py``) rejects what it must: a trajectory played
faster, samples off the path, a velocity that is not the positions' derivative."""

from dataclasses import replace

import numpy as np
import pytest
from limit_oracle import assert_within_limits
from timing_paths import NAMES10, smooth_path, uniform_limits

from vkc_up.timing import parameterize

NAMES = NAMES10[:4]
LIMITS = uniform_limits(NAMES)


@pytest.fixture(scope="module", params=["toppra", "ruckig"])
def timed(request):
    q = smooth_path(np.random.default_rng(3), n=40, dof=4)
    return q, parameterize(q, NAMES, LIMITS, method=request.param)


def test_a_verified_trajectory_passes(timed):
    q, traj = timed
    assert_within_limits(traj, LIMITS, q)


def test_half_the_sample_times_is_caught(timed):
    q, traj = timed
    with pytest.raises(AssertionError, match="spacing"):
        assert_within_limits(replace(traj, t=traj.t / 2), LIMITS, q)


def test_twice_as_fast_on_the_nominal_grid_is_caught(timed):
    """Every second sample kept, velocities doubled and accelerations quadrupled: the same path in half
    the time, on a correct 1 / rate grid -- only the limits can tell."""
    q, traj = timed
    fast = replace(traj, t=traj.t[: len(traj.t[::2])], q=traj.q[::2], qd=2 * traj.qd[::2],
                   qdd=4 * traj.qdd[::2], qddd=None if traj.qddd is None else 8 * traj.qddd[::2])
    fast.t[-1] = fast.t[-2] + 1.0 / traj.rate_hz
    with pytest.raises(AssertionError, match="velocity|acceleration|jerk"):
        assert_within_limits(fast, LIMITS, q)


def test_a_velocity_that_is_not_the_derivative_is_caught(timed):
    q, traj = timed
    with pytest.raises(AssertionError, match="trapezoid"):
        assert_within_limits(replace(traj, qd=0.5 * traj.qd), LIMITS, q)


def test_samples_off_the_path_are_caught(timed):
    q, traj = timed
    other = smooth_path(np.random.default_rng(4), n=40, dof=4)
    other[0], other[-1] = q[0], q[-1]
    with pytest.raises(AssertionError, match="off the path"):
        assert_within_limits(traj, LIMITS, other)
