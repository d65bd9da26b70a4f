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

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from vkc_up.errors import RobotError
from vkc_up.robots.model import RobotDescription

#: Samples drawn for a reach model by default.
DEFAULT_SAMPLES = 20000
#: Height band width (m).
DEFAULT_BAND = 0.1
#: Configurations of a robot's :class:`ReachSamples` by default: enough that a target's approach and
#: height (within a few degrees and centimetres) leave some dozens.
DEFAULT_POSE_SAMPLES = 60000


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


def tcp_poses(robot: RobotDescription, n: int, seed: int = 0) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """``(group joint names, configurations (n, k), TCP poses (n, 4, 4))`` of ``n`` random group
    configurations within the joint limits (revolute ones unbounded: [-pi, pi]), the base at the
    origin."""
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
    cols = [k for k, name in enumerate(names) if name in robot.group]
    return tuple(names[k] for k in cols), Q[:, cols], ee @ robot.tool.tcp


def tcp_points(robot: RobotDescription, n: int, seed: int = 0) -> np.ndarray:
    """World TCP positions (n, 3) of ``n`` random group configurations, the base at the origin."""
    return tcp_poses(robot, n, seed)[2][:, :3, 3]


#: the most samples :func:`reach_model` takes: the batch forward kinematics holds a 4x4 pose per link
#: and sample (a 30-link robot: about 0.8 GB at this cap)
MAX_SAMPLES = 200_000


def reach_model(robot: RobotDescription, samples: int = DEFAULT_SAMPLES, band: float = DEFAULT_BAND,
                seed: int = 0) -> ReachModel:
    """Sample the robot's TCP over its group's joint space (deterministic for a seed)."""
    if samples < 1 or not band > 0:
        raise RobotError(f"reach model needs samples >= 1 and band > 0, got {samples}, {band}")
    if samples > MAX_SAMPLES:
        raise RobotError(f"reach model: {samples} samples are more than the cap of {MAX_SAMPLES}")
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


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class ReachSamples:
    """Random group configurations and their TCP poses, the base at the origin, read backwards.

    A sample whose tool orientation matches a target's up to a turn about the vertical (the one
    rotation a planar base adds) and whose TCP height matches the target's says where the base must
    stand, turned how, and how the arm is posed, to put the TCP (almost) on the target: an inverse
    reachability map for that target's approach. It also bounds how far the arm reaches *with that
    approach*, which for a top-down grasp is well short of the reach at any orientation.

    Attributes:
        robot: the robot's name.
        names: the group's joints (columns of ``q``).
        q: configurations (n, k).
        tcp: TCP poses (n, 4, 4) with the base at the origin.
    """

    robot: str
    names: tuple[str, ...]
    q: np.ndarray
    tcp: np.ndarray

    def matching(self, position, rotation: np.ndarray, tilt_tol: float,
                 dz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The samples that reach the TCP pose ``(position, rotation)`` from some base pose.

        Args:
            position: the target TCP position (world, m).
            rotation: the target TCP orientation (3 x 3, world).
            tilt_tol: largest angle (rad) between the sample's and the target's tool orientation
                once the base's turn is chosen (the vertical seen from the tool).
            dz: largest TCP height difference (m).

        Returns:
            ``(bases (m, 3) as x, y, yaw; arm configurations (m, k); horizontal TCP distance from
            the base axis (m,))`` of the matching samples.
        """
        p = np.asarray(position, float)
        r = np.asarray(rotation, float)
        ok = (self.tcp[:, 2, :3] @ r[2] >= np.cos(tilt_tol)) & (np.abs(self.tcp[:, 2, 3] - p[2]) <= dz)
        rot = self.tcp[ok, :3, :3]
        m = r @ np.transpose(rot, (0, 2, 1))  # the base turn (about z, up to the tilt left)
        yaw = np.arctan2(m[:, 1, 0] - m[:, 0, 1], m[:, 0, 0] + m[:, 1, 1])
        local = self.tcp[ok, :2, 3]
        c, s = np.cos(yaw), np.sin(yaw)
        xy = p[:2] - np.column_stack([c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1]])
        return np.column_stack([xy, yaw]), self.q[ok], np.hypot(local[:, 0], local[:, 1])


def reach_samples(robot: RobotDescription, samples: int = DEFAULT_POSE_SAMPLES, seed: int = 0) -> ReachSamples:
    """:class:`ReachSamples` of ``samples`` random configurations (deterministic for a seed)."""
    if samples < 1:
        raise RobotError(f"reach samples need samples >= 1, got {samples}")
    names, q, tcp = tcp_poses(robot, samples, seed)
    return ReachSamples(robot.name, names, q, tcp)


class RobotReach:
    """The reach of one robot description: its :class:`ReachModel` and :class:`ReachSamples` (default
    sizes and seed), each computed on first use and kept. Get it through :func:`robot_reach`, the
    one cache the task layouts and the motion layer's base seeds share."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot

    @cached_property
    def model(self) -> ReachModel:
        """:func:`reach_model` of the robot."""
        return reach_model(self.robot)

    @cached_property
    def samples(self) -> ReachSamples:
        """:func:`reach_samples` of the robot."""
        return reach_samples(self.robot)


@lru_cache(maxsize=16)
def robot_reach(robot: RobotDescription) -> RobotReach:
    """The :class:`RobotReach` of ``robot``, computed once per description (descriptions are
    immutable and hashed by identity: a changed robot file, or a variant made with
    :func:`dataclasses.replace`, is another one, with its own TCP offset, joint limits and base
    height)."""
    return RobotReach(robot)


#: Searches of :func:`lowest_top_tcp`: random starts, candidates kept, rounds of local perturbation.
LOW_SEARCH = (20000, 64, 60)


def lowest_top_tcp(robot: RobotDescription, distance: float, tilt: float, seed: int = 0) -> float:
    """The lowest TCP height (m) found with the approach pointing down (within ``tilt`` rad) and the
    TCP at least ``distance`` from the base axis, over the group's joint limits (collisions not
    checked, the base at the origin); inf if none is found.

    Random configurations rarely land on the edge of the workspace, where a floor grasp lies, so the
    best of them are refined by a seeded local search (:data:`LOW_SEARCH`: each round perturbs every
    kept configuration eight times with a shrinking step and keeps the best); a configuration's score
    is its TCP height plus a steep penalty for the distance and tilt it lacks.
    """
    vkc = robot.vkc()
    limits = vkc.limits()
    names = vkc.joint_names
    cols = [k for k, name in enumerate(names) if name in robot.group]
    lo = np.array([-np.pi if limits[names[k]][0] is None else limits[names[k]][0] for k in cols])
    hi = np.array([np.pi if limits[names[k]][1] is None else limits[names[k]][1] for k in cols])
    approach = robot.tool.tcp[:3, :3] @ np.asarray(robot.tool.approach, float)  # in the EE frame
    rng = np.random.default_rng(seed)

    def score(group_q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Q = np.zeros((len(group_q), len(names)))
        Q[:, cols] = group_q
        ee = vkc.fk_batch(Q)[robot.ee_link]
        tcp = ee @ robot.tool.tcp
        down = np.arccos(np.clip(-(ee[:, :3, :3] @ approach)[:, 2], -1.0, 1.0))
        lack = (np.maximum(0.0, distance - np.hypot(tcp[:, 0, 3], tcp[:, 1, 3]))
                + np.maximum(0.0, down - tilt) + np.maximum(0.0, -tcp[:, 2, 3]))
        return tcp[:, 2, 3] + 10.0 * lack, lack

    starts, keep, rounds = LOW_SEARCH
    q = rng.uniform(lo, hi, (starts, len(cols)))
    s, lack = score(q)
    step = 0.3
    for _ in range(rounds + 1):
        best = np.argsort(s)[:keep]
        q, s, lack = q[best], s[best], lack[best]
        trial = np.clip(np.repeat(q, 8, axis=0) + rng.normal(0.0, step, (len(q) * 8, len(cols))), lo, hi)
        ts, tl = score(trial)
        q, s, lack = np.vstack([q, trial]), np.concatenate([s, ts]), np.concatenate([lack, tl])
        step *= 0.93
    feasible = s[lack <= 1e-9]
    return float(feasible.min()) if len(feasible) else math.inf
