"""Where a mobile base cannot stand: the padded footprints of the bodies down at its height.

:class:`Footprints` holds every rigid body that reaches down to the base's height, as its box in its
own frame padded by the base's radius: a base position inside one would put the base into that
body. The whole-body IK seeder (:mod:`vkc_up.motion.base_seeds`) draws bases outside them, keeps the
iterations outside them (:meth:`Footprints.push_out`) and measures how close to a target a free
base can stand (:func:`closest_free`).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

#: height (m) below which a body's bottom makes it a footprint the base cannot stand in.
FOOTPRINT_HEIGHT = 0.4
#: how far (m) beyond a footprint's border :meth:`Footprints.push_out` puts the base.
PUSH_EPS = 1e-3


class Footprints:
    """The padded footprints of ``session``'s world (the robot's own body and articulated bodies
    excepted) and the base radius they are padded by.

    Attributes:
        radius: half the smaller horizontal extent of the robot's base (m).
        boxes: ``(lo, hi, position, rotation)`` per footprint: its padded box in its own frame
            and that frame in the world.
    """

    def __init__(self, session) -> None:
        self.radius = _base_radius(session)
        self.boxes = self._boxes(session)

    def _boxes(self, session) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Every rigid body that reaches down to the base's height: its box in its own frame,
        padded by the base radius in x and y, and that frame. Articulated bodies are left to the
        collision check: the box of an opened cabinet covers the floor in front of it, where the
        robot must stand to reach inside."""
        out = []
        w = session.world
        for name, body in w.bodies.items():
            if name == session.body.name or body.joints:
                continue
            if w.aabb(name)[0][2] > FOOTPRINT_HEIGHT:  # above the base (a shelf): the arm's business
                continue
            lo, hi, pos, rot = w.local_aabb(name)
            pad = np.array([self.radius, self.radius, 0.0])
            out.append((lo - pad, hi + pad, pos, rot))
        return out

    def outside_all(self, xy: np.ndarray) -> np.ndarray:
        """:meth:`outside` of many base positions ``xy`` (n, 2) at once."""
        p = np.column_stack([xy, np.full(len(xy), FOOTPRINT_HEIGHT / 2)])
        out = np.ones(len(xy), bool)
        for lo, hi, pos, rot in self.boxes:
            local = (p - pos) @ rot
            out &= ~np.all((local[:, :2] >= lo[:2]) & (local[:, :2] <= hi[:2]), axis=1)
        return out

    def outside(self, xy: np.ndarray) -> bool:
        """The base position ``xy`` (at the base's height) is outside every padded footprint."""
        p = np.array([xy[0], xy[1], FOOTPRINT_HEIGHT / 2])
        for lo, hi, pos, rot in self.boxes:
            local = rot.T @ (p - pos)
            if np.all(local[:2] >= lo[:2]) and np.all(local[:2] <= hi[:2]):
                return False
        return True

    def push_out(self, xy: np.ndarray) -> np.ndarray:
        """``xy`` moved to the nearest border of each padded footprint it lies in (unchanged when
        outside all of them)."""
        p = np.array([xy[0], xy[1], FOOTPRINT_HEIGHT / 2])
        for lo, hi, pos, rot in self.boxes:
            local = rot.T @ (p - pos)
            if np.all(local[:2] >= lo[:2]) and np.all(local[:2] <= hi[:2]):
                gaps = np.array([local[0] - lo[0], hi[0] - local[0], local[1] - lo[1], hi[1] - local[1]])
                k = int(np.argmin(gaps))
                local[k // 2] = (lo, hi)[k % 2][k // 2] + (-PUSH_EPS if k % 2 == 0 else PUSH_EPS)
                p = pos + rot @ local
        return p[:2]

    def exit_distance(self, target: np.ndarray, phi: float, limit: float) -> float:
        """How far from ``target`` along the horizontal direction ``phi`` the base first stands
        outside every padded footprint (``limit`` if not before): the ray leaves each footprint it
        is in through the nearer side of that box."""
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        origin = np.array([target[0], target[1], FOOTPRINT_HEIGHT / 2])
        r = 0.0
        for _ in range(4 * len(self.boxes) + 1):
            p = origin + r * u
            inside = None
            for lo, hi, pos, rot in self.boxes:
                local = rot.T @ (p - pos)
                if np.all(local[:2] >= lo[:2]) and np.all(local[:2] <= hi[:2]):
                    inside = (lo, hi, local, rot.T @ u)
                    break
            if inside is None or r >= limit:
                return min(r, limit)
            lo, hi, local, ul = inside
            r += min((hi[i] - local[i]) / ul[i] if ul[i] > 0 else (lo[i] - local[i]) / ul[i]
                     for i in range(2) if abs(ul[i]) > 1e-12) + PUSH_EPS
        return limit


def _base_radius(session) -> float:
    """Half the smaller horizontal extent of the robot's base (the links rigid with its root),
    measured with the base at yaw 0 (a world AABB of a turned base is larger)."""
    import pybullet as pb

    w, b = session.world, session.body
    root = min(i for i, ref in b.link_refs.items() if ref.owner == "robot")
    saved = w.get_q(b, session.base_joints)
    try:
        w.set_q(b, dict.fromkeys(session.base_joints, 0.0))
        boxes = [pb.getAABB(b.uid, i, physicsClientId=w.cid) for i in b.rigid_group(root)]
    finally:
        w.set_q(b, saved)
    lo = np.min([x[0] for x in boxes], axis=0)
    hi = np.max([x[1] for x in boxes], axis=0)
    return float(min(hi[0] - lo[0], hi[1] - lo[1]) / 2)


def closest_free(fp: Footprints, target: np.ndarray, free: Callable[[float, float, float], bool],
                 rng: np.random.Generator, limit: float, directions: int = 72, step: float = 0.1,
                 enough: float | None = None) -> float | None:
    """The smallest horizontal distance from ``target`` at which a base facing it is free
    (``free(x, y, yaw)``), up to ``limit`` (None if none is); with ``enough``, the first such
    distance found that is not beyond it.

    Along each of ``directions`` evenly spaced bearings (turned by a random phase) the base is
    put where it leaves the footprints (:meth:`Footprints.exit_distance`) and moved out by ``step``
    while it collides, the last step then halved four times; bearings are visited nearest exit
    first, so the search stops at the first bearing whose exit lies beyond the best distance found.
    """
    phase = rng.uniform(0.0, 2 * math.pi / directions)
    phis = phase + np.arange(directions) * (2 * math.pi / directions)
    exits = sorted((fp.exit_distance(target, float(phi), limit), float(phi)) for phi in phis)
    best = None
    for r0, phi in exits:
        if best is not None and r0 >= best:
            break
        u = np.array([math.cos(phi), math.sin(phi)])
        yaw = math.atan2(-u[1], -u[0])

        def free_at(r: float) -> bool:
            xy = target[:2] + r * u
            return free(xy[0], xy[1], yaw)

        r = r0
        while r < limit and (best is None or r < best) and not free_at(r):
            r += step
        if r >= limit or (best is not None and r >= best):
            continue
        lo = max(r0, r - step)
        for _ in range(4 if r > r0 else 0):  # the border between the last collision and r
            mid = (lo + r) / 2
            lo, r = (lo, mid) if free_at(mid) else (mid, r)
        best = r
        if enough is not None and best <= enough:
            break
    return best
