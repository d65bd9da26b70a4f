import dataclasses

import numpy as np
import pytest
from timing_paths import NAMES10, smooth_path, uniform_limits

from vkc_up.errors import TimingError
from vkc_up.timing import VerificationOptions, parameterize, verify

NAMES = NAMES10[:4]


@pytest.fixture(scope="module")
def traj_and_path():
    q = smooth_path(np.random.default_rng(21), n=40, dof=4)
    return parameterize(q, NAMES, uniform_limits(NAMES), method="ruckig"), q


def test_passing_report_has_ratios_and_deviation(traj_and_path):
    traj, q = traj_and_path
    rep = verify(traj, uniform_limits(NAMES), q)
    assert rep.ok and rep.violations == []
    assert set(rep.max_ratio) == {"velocity", "acceleration", "jerk"}
    assert 0 < rep.max_path_deviation < rep.path_tolerance
    rep.raise_if_failed()


def test_limit_violation_names_joint_and_time(traj_and_path):
    traj, q = traj_and_path
    tight = {n: lim.scaled(jerk=0.5) for n, lim in uniform_limits(NAMES).items()}
    rep = verify(traj, tight, q)
    assert not rep.ok
    assert any("jerk" in v and "joint_" in v and "t=" in v for v in rep.violations)
    with pytest.raises(TimingError, match="failed verification"):
        rep.raise_if_failed()


def test_position_limit_violation(traj_and_path):
    traj, q = traj_and_path
    lim = uniform_limits(NAMES)
    hi = float(traj.q[:, 0].max())
    lim[NAMES[0]] = type(lim[NAMES[0]])(NAMES[0], -50, hi - 0.05, 1.0, 2.0, 50.0)
    rep = verify(traj, lim)
    assert not rep.ok and "above upper" in rep.violations[0]


def test_corner_cutting_is_caught(traj_and_path):
    traj, q = traj_and_path
    shifted = q.copy()
    shifted[len(q) // 2 :, 1] += 0.1  # the "checked" path now bends where the trajectory does not
    rep = verify(traj, uniform_limits(NAMES), shifted)
    assert not rep.ok and "leaves the checked path" in rep.violations[-1]


def test_closed_chain_hook_is_evaluated(traj_and_path):
    traj, q = traj_and_path
    seen = []

    def grasp_error(qmap):
        seen.append(qmap)
        return abs(qmap[NAMES[0]] - q[0, 0])  # "closed" only while joint 0 stays at its start

    rep = verify(traj, uniform_limits(NAMES), q, closed_chain=grasp_error,
                 options=VerificationOptions(closed_chain_tolerance=1e-3))
    assert seen and set(seen[0]) == set(NAMES)
    assert not rep.ok and "closed chain opens" in rep.violations[-1]
    ok = verify(traj, uniform_limits(NAMES), q, closed_chain=lambda qm: 0.0)
    assert ok.ok and ok.max_closed_chain_error == 0.0


def test_parameterize_raises_when_closed_chain_fails():
    q = smooth_path(np.random.default_rng(22), n=20, dof=4)
    with pytest.raises(TimingError, match="closed chain opens"):
        parameterize(q, NAMES, uniform_limits(NAMES), closed_chain=lambda qm: 1.0)


def test_bad_path_argument(traj_and_path):
    traj, q = traj_and_path
    with pytest.raises(TimingError, match="columns"):
        verify(traj, uniform_limits(NAMES), q[:, :2])
    with pytest.raises(TimingError, match="finite"):
        verify(traj, uniform_limits(NAMES), [1.0, 2.0])
    with pytest.raises(TimingError, match="no limits"):
        verify(traj, uniform_limits(NAMES[:2]), q)


def test_position_below_lower_limit(traj_and_path):
    traj, q = traj_and_path
    lim = uniform_limits(NAMES)
    lo = float(traj.q[:, 2].min())
    lim[NAMES[2]] = type(lim[NAMES[2]])(NAMES[2], lo + 0.05, 50, 1.0, 2.0, 50.0)
    rep = verify(traj, lim)
    assert not rep.ok and f"joint '{NAMES[2]}'" in rep.violations[0] and "below lower" in rep.violations[0]


def test_trajectory_not_at_rest_is_caught(traj_and_path):
    traj, q = traj_and_path

    def drifting(t):  # the same motion on a conveyor: joint 3 gains a constant velocity
        pos, vel, acc, jerk = traj.evaluate(t)
        pos, vel = pos.copy(), vel.copy()
        pos[:, 3] += 0.01 * t
        vel[:, 3] += 0.01
        return pos, vel, acc, jerk

    moving = dataclasses.replace(traj, evaluate=drifting)
    rep = verify(moving, uniform_limits(NAMES), q)
    assert not rep.ok
    assert [v for v in rep.violations if "not at rest" in v] == [
        "trajectory not at rest at its start (|qd| or |qdd| = 0.01)",
        "trajectory not at rest at its end (|qd| or |qdd| = 0.01)",
    ]
