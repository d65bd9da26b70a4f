"""Random paths and limits of every shape: each call either returns a verified trajectory or raises
TimingError — never another exception (seeded, numpy default_rng)."""

import numpy as np
import pytest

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


@pytest.mark.parametrize("seed", range(8))
def test_random_inputs_give_verified_trajectories_or_timing_errors(seed):
    q, names, lim = _case(seed)
    for method in ("toppra", "ruckig"):
        try:
            traj = parameterize(q, names, lim, method=method)
        except TimingError:
            continue
        assert traj.report.ok
        np.testing.assert_allclose(traj.q[-1], q[-1], atol=1e-9)
