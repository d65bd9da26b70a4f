"""Shared path generators for the timing tests (real paths, seeded)."""

import numpy as np

from vkc_up.timing import JointLimits


def smooth_path(rng: np.random.Generator, n: int = 100, dof: int = 10, amplitude: float = 1.0) -> np.ndarray:
    """A smooth random joint path: a sum of three sine harmonics per joint, sampled at n points."""
    s = np.linspace(0.0, 1.0, n)
    q = np.zeros((n, dof))
    for k in range(1, 4):
        q += amplitude * rng.normal(size=dof) * np.sin(np.pi * k * s[:, None] + rng.uniform(0, 6, size=dof)) / k
    return q


def polyline_path(rng: np.random.Generator, n: int = 6, dof: int = 10, step: float = 0.4) -> np.ndarray:
    """An RRT-like path: a few waypoints joined by long straight segments with sharp corners."""
    return np.cumsum(rng.normal(size=(n, dof)) * step, axis=0)


def uniform_limits(names, velocity=1.0, acceleration=2.0, jerk=50.0, bound=50.0):
    return {n: JointLimits(n, -bound, bound, velocity, acceleration, jerk) for n in names}


NAMES10 = [f"joint_{i}" for i in range(10)]
