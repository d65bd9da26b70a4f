import numpy as np
import pytest
from timing_paths import NAMES10, polyline_path, smooth_path, uniform_limits

from vkc_up.errors import TimingError
from vkc_up.timing import JointLimits, ToppraAttempt, ToppraOptions, parameterize, verify
from vkc_up.timing.verify import check_times


def _independent_limit_check(traj, limits, rate=1000.0):
    """Re-check limits at 1 kHz straight from the continuous representation."""
    t = check_times(traj.duration, rate)
    _, qd, qdd, _ = traj.evaluate(t)
    v = np.array([limits[n].velocity for n in traj.joint_names])
    a = np.array([limits[n].acceleration for n in traj.joint_names])
    return np.abs(qd).max(axis=0) / v, np.abs(qdd).max(axis=0) / a


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_smooth_10dof_paths_respect_limits_at_1khz(seed):
    rng = np.random.default_rng(seed)
    q = smooth_path(rng)
    vel = rng.uniform(0.5, 3.0, size=10)
    acc = rng.uniform(1.0, 6.0, size=10)
    limits = {n: JointLimits(n, -50, 50, v, a, 100.0) for n, v, a in zip(NAMES10, vel, acc)}
    traj = parameterize(q, NAMES10, limits, method="toppra", rate_hz=100.0)
    assert traj.report.ok and traj.report.samples >= traj.duration * 1000
    rv, ra = _independent_limit_check(traj, limits)
    assert rv.max() <= 1.0 + 1e-6 and ra.max() <= 1.0 + 1e-6
    assert rv.max() > 0.9  # time-optimal: on these long smooth paths some joint runs near its velocity limit
    # rest to rest, ends on the path ends, samples on the 100 Hz grid
    np.testing.assert_allclose(traj.qd[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(traj.qd[-1], 0.0, atol=1e-9)
    np.testing.assert_allclose(traj.q[0], q[0], atol=1e-9)
    np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)
    np.testing.assert_allclose(np.diff(traj.t), 0.01, atol=1e-12)
    assert traj.report.max_path_deviation < traj.report.path_tolerance


def test_sharp_cornered_path_stays_on_the_checked_polyline():
    q = polyline_path(np.random.default_rng(7))
    limits = uniform_limits(NAMES10)
    traj = parameterize(q, NAMES10, limits)
    assert traj.report.max_path_deviation < 0.01
    # the path corners force slow-downs: it passes every corner waypoint
    corner = traj.evaluate(check_times(traj.duration, 1000.0))[0]
    for w in q[1:-1]:
        assert np.linalg.norm(corner - w, axis=1).min() < 0.01


def test_own_evaluator_matches_toppra_parametrize_const_accel():
    from toppra.parametrizer import ParametrizeConstAccel

    q = smooth_path(np.random.default_rng(11), n=30, dof=4)
    names = NAMES10[:4]
    traj = parameterize(q, names, uniform_limits(names))
    ev = traj.evaluate
    ref = ParametrizeConstAccel(ev.path, ev.ss, ev.sd)
    t = np.linspace(0, traj.duration, 777)
    q1, qd1, qdd1, _ = ev(t)
    tr = t / ev.f
    np.testing.assert_allclose(q1, ref(tr), atol=1e-9)
    np.testing.assert_allclose(qd1, ref(tr, 1) / ev.f, atol=1e-9)
    np.testing.assert_allclose(qdd1, ref(tr, 2) / ev.f**2, atol=1e-7)


def test_failed_parameterisation_is_retried():
    # Two gridpoints: toppra pins the path velocity to 0 at both, so the path never moves — a real
    # failed parameterisation that must be detected and retried on the next attempt's grid.
    q = smooth_path(np.random.default_rng(3), n=40, dof=10)
    limits = uniform_limits(NAMES10)
    fine = ToppraAttempt(grid_error=1e-4, min_subdivisions=2)
    opts = ToppraOptions(attempts=(ToppraAttempt(gridpoints=2), fine))
    traj = parameterize(q, NAMES10, limits, toppra_options=opts)
    assert traj.info["attempts"] == 2
    assert "zero path velocity" in traj.info["failed_attempts"][0]
    assert traj.report.ok


def test_grid_too_coarse_fails_verification_then_retries():
    q = smooth_path(np.random.default_rng(4), n=40, dof=10)
    fine = ToppraAttempt(grid_error=1e-4, min_subdivisions=2)
    opts = ToppraOptions(attempts=(ToppraAttempt(gridpoints=4), fine))
    traj = parameterize(q, NAMES10, uniform_limits(NAMES10), toppra_options=opts)
    assert traj.info["attempts"] == 2
    assert "verification failed" in traj.info["failed_attempts"][0]


def test_every_attempt_failing_raises_timing_error():
    q = polyline_path(np.random.default_rng(1), n=5, dof=3, step=1.0)
    names = NAMES10[:3]
    limits = {n: JointLimits(n, -100, 100, 1.0, 1e-12, 50.0) for n in names}
    with pytest.raises(TimingError, match=r"TOPPRA could not parameterise.*attempt 0.*attempt 1.*attempt 2"):
        parameterize(q, names, limits)


def test_rate_is_respected_and_verification_rejects_tighter_limits():
    q = smooth_path(np.random.default_rng(9), n=50, dof=3)
    names = NAMES10[:3]
    limits = uniform_limits(names)
    traj = parameterize(q, names, limits, rate_hz=250.0)
    np.testing.assert_allclose(np.diff(traj.t), 1 / 250.0, atol=1e-12)
    tighter = {n: lim.scaled(velocity=0.5) for n, lim in limits.items()}
    report = verify(traj, tighter, q)
    assert not report.ok and "velocity" in report.violations[0] and "joint_" in report.violations[0]
