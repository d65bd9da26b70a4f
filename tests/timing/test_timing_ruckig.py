import numpy as np
import pytest
from limit_oracle import assert_within_limits
from timing_paths import NAMES10, polyline_path, smooth_path, uniform_limits

from vkc_up.errors import TimingError
from vkc_up.timing import JointLimits, RuckigOptions, parameterize
from vkc_up.timing.parameterize import DEFAULT_RATE_HZ
from vkc_up.timing.verify import check_times


@pytest.mark.parametrize("seed", [0, 1])
def test_random_smooth_10dof_paths_respect_jerk_limits_at_1khz(seed):
    rng = np.random.default_rng(seed)
    q = smooth_path(rng)
    vel = rng.uniform(0.5, 3.0, size=10)
    acc = rng.uniform(1.0, 6.0, size=10)
    jerk = rng.uniform(10.0, 100.0, size=10)
    limits = {n: JointLimits(n, -50, 50, v, a, j) for n, v, a, j in zip(NAMES10, vel, acc, jerk)}
    traj = parameterize(q, NAMES10, limits, method="ruckig")
    assert traj.method == "ruckig"
    assert_within_limits(traj, limits, q)
    t = check_times(traj.duration, 1000.0)
    _, qd, qdd, qddd = traj.evaluate(t)
    assert (np.abs(qd).max(axis=0) <= vel * (1 + 1e-6)).all()
    assert (np.abs(qdd).max(axis=0) <= acc * (1 + 1e-6)).all()
    assert (np.abs(qddd).max(axis=0) <= jerk * (1 + 1e-6)).all()
    # finite differences of acceleration agree with the exact jerk bound (mean value theorem)
    fd = np.abs(np.diff(qdd, axis=0) / np.diff(t)[:, None]).max(axis=0)
    assert (fd <= jerk * (1 + 1e-6)).all()
    # rest to rest including acceleration, ends on the path ends, on the default rate's grid
    for k in (0, -1):
        np.testing.assert_allclose(traj.qd[k], 0.0, atol=1e-9)
        np.testing.assert_allclose(traj.qdd[k], 0.0, atol=1e-9)
    np.testing.assert_allclose(traj.q[0], q[0], atol=1e-9)
    np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)
    np.testing.assert_allclose(np.diff(traj.t), 1.0 / DEFAULT_RATE_HZ, atol=1e-9)
    assert traj.report.max_path_deviation < 0.01
    assert traj.qddd is not None


def test_vectorised_evaluator_matches_ruckig_at_time():
    q = smooth_path(np.random.default_rng(5), n=30, dof=4)
    names = NAMES10[:4]
    traj = parameterize(q, names, uniform_limits(names), method="ruckig")
    t = np.linspace(0.0, traj.duration, 1234)
    mine = traj.evaluate(t)
    ref = traj.evaluate.at_time_reference(t)
    for k in range(3):
        np.testing.assert_allclose(mine[k], ref[k], atol=1e-9)


def test_polyline_path_with_low_jerk_stays_on_path():
    q = polyline_path(np.random.default_rng(8))
    limits = uniform_limits(NAMES10, jerk=10.0)
    traj = parameterize(q, NAMES10, limits, method="ruckig")
    assert traj.report.max_ratio["jerk"] <= 1.0 + 1e-6
    assert traj.report.max_path_deviation < 0.01


def test_ruckig_failure_is_reported():
    q = smooth_path(np.random.default_rng(2), n=30, dof=3)
    names = NAMES10[:3]
    opts = RuckigOptions(retries=0, velocity_scale=0.999)  # no room left for the reference to brake
    with pytest.raises(TimingError, match="Ruckig could not time the path.*jerk limits leave no acceleration"):
        parameterize(q, names, uniform_limits(names), method="ruckig", ruckig_options=opts)


@pytest.mark.parametrize("rate", [20.0, 50.0])
def test_other_control_rates(rate):
    q = smooth_path(np.random.default_rng(12), n=30, dof=4)
    names = NAMES10[:4]
    traj = parameterize(q, names, uniform_limits(names), method="ruckig", rate_hz=rate)
    assert_within_limits(traj, uniform_limits(names), q)
    np.testing.assert_allclose(np.diff(traj.t), 1.0 / rate, atol=1e-9)
    np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)
