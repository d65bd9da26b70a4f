"""Random paths and limits of every shape: legal ones give verified trajectories, corrupted ones a
TimingError that says what is wrong — never another exception (seeded, numpy default_rng)."""

import numpy as np
import pytest

from limit_oracle import assert_within_limits

from vkc_up.errors import TimingError
from vkc_up.timing import JointLimits, parameterize


def _case(seed: int):
    rng = np.random.default_rng(1000 + seed)
    dof, n = int(rng.integers(1, 13)), int(rng.integers(2, 60))
    kind, scale = int(rng.integers(0, 3)), 10 ** rng.uniform(-4, 0.5)
    if kind == 0:  # random walk: sharp corners everywhere
        q = np.cumsum(rng.normal(size=(n, dof)) * scale, axis=0)
    elif kind == 1:  # smooth
        s = np.linspace(0, 1, n)[:, None]
        q = np.sin(rng.uniform(1, 8, size=dof) * s + rng.uniform(0, 6, size=dof)) * scale * 5
    else:  # few corners, finely resampled, with jitter
        q = np.repeat(np.cumsum(rng.normal(size=(max(2, n // 8), dof)) * scale, axis=0), 8, axis=0)[:n]
        q = q + rng.normal(size=q.shape) * scale * 1e-3
    lo = q.min(0) - rng.uniform(0, 0.5, dof) * (rng.random(dof) < 0.7)  # some joints touch limits
    hi = np.maximum(q.max(0) + rng.uniform(0, 0.5, dof) * (rng.random(dof) < 0.7), lo + 1e-6)
    names = [f"j{i}" for i in range(dof)]
    lim = {nm: JointLimits(nm, lo[i], hi[i], 10 ** rng.uniform(-0.3, 0.7), 10 ** rng.uniform(0, 1),
                           10 ** rng.uniform(1, 2)) for i, nm in enumerate(names)}
    return q, names, lim


def _nan(q, names, lim, rng):
    q[int(rng.integers(len(q))), int(rng.integers(q.shape[1]))] = np.nan
    return q, names, lim


def _outside(q, names, lim, rng):
    i, j = int(rng.integers(len(q))), int(rng.integers(q.shape[1]))
    q[i, j] = lim[names[j]].upper + rng.uniform(0.01, 1.0)
    return q, names, lim


def _repeated(q, names, lim, rng):
    i = int(rng.integers(len(q)))
    return np.insert(q, i, q[i], axis=0), names, lim


def _unlimited(q, names, lim, rng):
    gone = names[int(rng.integers(len(names)))]
    return q, names, {n: v for n, v in lim.items() if n != gone}


def _extra_column(q, names, lim, rng):
    return np.hstack([q, rng.normal(size=(len(q), 1))]), names, lim


def _one_waypoint(q, names, lim, rng):
    return q[int(rng.integers(len(q)))][None, :], names, lim


#: corruption -> (how to corrupt a legal case, what the TimingError must say)
CORRUPTIONS = {
    "not finite": (_nan, "not finite"),
    "outside its limits": (_outside, "above upper limit"),
    "repeated waypoint": (_repeated, "repeat"),
    "joint without limits": (_unlimited, "has no limits"),
    "extra column": (_extra_column, "columns but"),
    "one waypoint": (_one_waypoint, "at least 2 are needed"),
}


@pytest.mark.parametrize("method", ["toppra", "ruckig"])
@pytest.mark.parametrize("seed", range(8))
def test_random_legal_inputs_give_verified_trajectories(seed, method):
    q, names, lim = _case(seed)
    traj = parameterize(q, names, lim, method=method)
    assert_within_limits(traj, lim, q)
    np.testing.assert_allclose(traj.q[0], q[0], atol=1e-9)
    np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)


@pytest.mark.parametrize("corruption", sorted(CORRUPTIONS))
@pytest.mark.parametrize("seed", range(4))
def test_random_corrupted_inputs_raise_timing_errors(seed, corruption):
    corrupt, message = CORRUPTIONS[corruption]
    q, names, lim = corrupt(*_case(seed), np.random.default_rng(seed))
    for method in ("toppra", "ruckig"):
        with pytest.raises(TimingError, match=message):
            parameterize(q, names, lim, method=method)
