"""The reach model: how far from the base axis the tool gets, by height, computed once per robot.

Whole-body IK converges quickly when the base is seeded where the arm can reach the target, so the
model answers "at which distances from a target may the base stand": the robot stands at the origin
(virtual base at (0, 0, 0)), random group configurations within the joint limits are sampled with a
seeded generator, and the TCP's horizontal distance from the base's vertical axis is recorded per
height band (samples below the floor, z < 0, are dropped). :func:`base_ring` turns that into the ring ``r_min <= |base - target|_xy <= r_max``.

Self-collision and collisions with the world are not checked here (the model is a seed, not a
guarantee), so ``r_min`` is typically near zero for arms that can fold over their base; the seeding
side treats it as a lower bound and adds the base's footprint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vkc_up.errors import RobotError
from vkc_up.robots.model import RobotDescription

#: Samples drawn for a reach model by default.
DEFAULT_SAMPLES = 20000
#: Height band width (m).
DEFAULT_BAND = 0.1


@dataclass(frozen=True)
class ReachModel:
    """Horizontal TCP reach per height band.

    Attributes:
        robot: the robot's name.
        band: band width (m); band ``i`` covers heights ``[z0 + i * band, z0 + (i + 1) * band)``.
        z0: the lowest band's lower edge (m above the floor).
        r_min, r_max: per band, the smallest / largest horizontal TCP distance from the base axis
            (NaN where no sample fell).
        counts: samples per band.
        samples: configurations drawn.
        seed: the generator's seed.
    """

    robot: str
    band: float
    z0: float
    r_min: tuple[float, ...]
    r_max: tuple[float, ...]
    counts: tuple[int, ...]
    samples: int
    seed: int

    @property
    def heights(self) -> tuple[float, float]:
        """The lowest and highest height the TCP reached (band edges)."""
        filled = [i for i, c in enumerate(self.counts) if c]
        return self.z0 + filled[0] * self.band, self.z0 + (filled[-1] + 1) * self.band

    @property
    def max_reach(self) -> float:
        """The largest horizontal reach at any height."""
        return float(np.nanmax(self.r_max))

    def band_of(self, z: float) -> int | None:
        """Index of the band holding height ``z``, or None if no sample reached it."""
        i = int(np.floor((z - self.z0) / self.band))
        if 0 <= i < len(self.counts) and self.counts[i] > 0:
            return i
        return None

    def summary(self) -> str:
        """A few readable lines: overall reach and a row per height band."""
        lo, hi = self.heights
        lines = [f"reach of {self.robot}: TCP up to {self.max_reach:.2f} m from the base axis, "
                 f"heights {lo:.2f}..{hi:.2f} m ({self.samples} samples, seed {self.seed})"]
        for i, c in enumerate(self.counts):
            if c:
                z = self.z0 + i * self.band
                lines.append(f"  z {z:5.2f}..{z + self.band:5.2f} m: r {self.r_min[i]:.2f}..{self.r_max[i]:.2f} m")
        return "\n".join(lines)


def tcp_points(robot: RobotDescription, n: int, seed: int = 0) -> np.ndarray:
    """World TCP positions (n, 3) of ``n`` random group configurations, the base at the origin."""
    vkc = robot.vkc()
    limits = vkc.limits()
    rng = np.random.default_rng(seed)
    names = vkc.joint_names
    Q = np.zeros((n, len(names)))
    for k, name in enumerate(names):
        if name in robot.group:
            lo, hi, _ = limits[name]
            lo = -np.pi if lo is None else lo
            hi = np.pi if hi is None else hi
            Q[:, k] = rng.uniform(lo, hi, n)
    ee = vkc.fk_batch(Q)[robot.ee_link]
    return (ee @ robot.tool.tcp)[:, :3, 3]


def reach_model(robot: RobotDescription, samples: int = DEFAULT_SAMPLES, band: float = DEFAULT_BAND,
                seed: int = 0) -> ReachModel:
    """Sample the robot's TCP over its group's joint space (deterministic for a seed)."""
    if samples < 1 or not band > 0:
        raise RobotError(f"reach model needs samples >= 1 and band > 0, got {samples}, {band}")
    P = tcp_points(robot, samples, seed)
    P = P[P[:, 2] >= 0.0]
    if len(P) == 0:
        raise RobotError(f"{robot.name}: no sampled TCP position is above the floor")
    r = np.hypot(P[:, 0], P[:, 1])
    z0 = float(np.floor(P[:, 2].min() / band) * band)
    idx = np.floor((P[:, 2] - z0) / band).astype(int)
    nb = int(idx.max()) + 1
    r_min = np.full(nb, np.nan)
    r_max = np.full(nb, np.nan)
    counts = np.bincount(idx, minlength=nb)
    np.fmin.at(r_min, idx, r)
    np.fmax.at(r_max, idx, r)
    return ReachModel(robot.name, band, z0, tuple(map(float, r_min)), tuple(map(float, r_max)),
                      tuple(map(int, counts)), samples, seed)


def base_ring(target_xyz, reach: ReachModel) -> tuple[float, float]:
    """``(r_min, r_max)``: the horizontal distances from the target at which the base may stand.

    Raises:
        RobotError: the target's height is outside every band the TCP reached.
    """
    z = float(target_xyz[2])
    i = reach.band_of(z)
    if i is None:
        lo, hi = reach.heights
        raise RobotError(f"{reach.robot} cannot reach height {z:.2f} m (its TCP reaches {lo:.2f}..{hi:.2f} m)")
    return reach.r_min[i], reach.r_max[i]
