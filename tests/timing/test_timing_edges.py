"""Awkward but legal paths: tiny moves, straight lines, reversals, joints that never move."""

import numpy as np
import pytest

from limit_oracle import assert_within_limits

from vkc_up.timing import JointLimits, VerificationOptions, parameterize

NAMES = ["a", "b", "c"]
LIM = {n: JointLimits(n, -20, 20, 1.0, 2.0, 20.0) for n in NAMES}
CASES = {
    "tiny move": [[0, 0, 0], [1e-6, 0, 0]],
    "straight line": [[0, 0, 0], [2, -1, 0.5]],
    "one joint moves": [[0, 0, 0], [0, 1, 0], [0, 2, 0]],
    "reversal": [[0, 0, 0], [1, 0, 0], [0, 0, 0]],
    "zigzag": [[0, 0, 0], [0.3, 0.3, 0], [0.6, 0, 0], [0.9, 0.3, 0], [1.2, 0, 0]],
}


@pytest.mark.parametrize("method", ["toppra", "ruckig"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_awkward_paths_are_timed_and_verified(case, method):
    q = np.array(CASES[case], float)
    traj = parameterize(q, NAMES, LIM, method=method)
    assert_within_limits(traj, LIM, q)
    np.testing.assert_allclose(traj.q[0], q[0], atol=1e-9)
    np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)
    assert traj.duration > 0
    if case == "one joint moves":
        np.testing.assert_allclose(traj.q[:, [0, 2]], 0.0, atol=1e-9)
    if case == "reversal":  # it reaches the turning point before coming back
        assert np.abs(traj.q[:, 0] - 1.0).min() < 0.01


@pytest.mark.parametrize("method", ["toppra", "ruckig"])
def test_path_clamped_at_a_joint_limit_stays_inside_it(method):
    # Planners clamp to joint limits: joint a runs to its upper limit, stays there, then leaves.
    lim = dict(LIM)
    lim["a"] = JointLimits("a", -1.0, 1.0, 1.0, 2.0, 20.0)
    q = np.array([[0, 0, 0], [1.0, 0, 0], [1.0, 0.8, 0], [0.2, 0.8, 0.3]])
    traj = parameterize(q, NAMES, lim, method=method)
    a = traj.evaluate(np.linspace(0.0, traj.duration, 20001))[0][:, 0]
    assert a.max() <= 1.0 + VerificationOptions().position_tol
    assert_within_limits(traj, lim, q)
