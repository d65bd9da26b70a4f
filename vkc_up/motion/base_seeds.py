"""Whole-body IK seeds for a mobile base: where the arm reaches the target, clear of the obstacles.

Uniform seeds in a box around the target put most bases inside the table the target lies on, or
too far for the arm, and each such seed costs a full damped-least-squares run before its collision
shows. :class:`BaseSeeder` draws the base instead on the ring of distances from which the robot's
reach model (:mod:`vkc_up.robots.reach`, computed once per robot and cached) says the tool gets to
the target's height, facing the target, rejects at once a base inside an obstacle's footprint (its
world AABB padded by the base's radius), and keeps a seed only if the whole posture - base and arm -
is collision-free, so the iterations start from postures that can become solutions.

When nothing can be reached, :meth:`BaseSeeder.closest_free` measures how close to the target a
collision-free base can stand, for a one-line reason ("no collision-free base pose reaches ...
within 1.06 m: closest 1.32 m").
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Mapping, Sequence

import numpy as np

from vkc_up.errors import RobotError

#: how far (m, m, rad) the iterations may move a seeded base: it already stands where the arm
#: reaches, clear of the obstacles; a free base would be pulled straight at the target, into the
#: table the target lies on.
BASE_SLACK = (0.4, 0.4, 3.2)
#: height (m) below which a body's bottom makes it a footprint the base cannot stand in.
FOOTPRINT_HEIGHT = 0.4
#: tries for one seed before the seeder gives up on it (each a footprint test, most a collision test).
SEED_TRIES = 40


@lru_cache(maxsize=8)
def robot_reach(model: str):
    """``(ReachModel, end-effector -> TCP translation)`` of a shipped robot or robot file, computed
    once per process."""
    from vkc_up.robots.description import load_robot
    from vkc_up.robots.reach import reach_model

    robot = load_robot(model)
    return reach_model(robot), np.array(robot.tool.tcp[:3, 3], float)


@dataclass
class SeedStats:
    """What the seeder did: seeds handed out and candidates rejected, by reason."""

    seeds: int = 0
    rejected: Counter = field(default_factory=Counter)

    def as_dict(self) -> dict:
        return {"seeds": self.seeds, "rejected": dict(self.rejected)}


class BaseSeeder:
    """Seeds for whole-body IK of ``joints`` towards ``target_xyz`` (see the module docstring).

    Args:
        session: the :class:`~vkc_up.motion.session.MotionSession`.
        joints: the solved joints (base joints first or anywhere; the arm's among them).
        target: the IK target (:class:`~vkc_up.motion.ik.IKTarget`): the ring is the reach model's
            at the tool centre point's height when the target is the end effector's pose, else
            widened by the TCP offset (a held object's root is about as far from the hand).
        bounds: optional per-joint boxes the base must also stay in.

    Raises:
        RobotError: the target's height is outside the robot's reach.
    """

    def __init__(self, session, joints: Sequence[str], target,
                 bounds: Mapping[str, tuple[float, float]] | None = None) -> None:
        from vkc_up.kinematics.se3 import quat_to_matrix
        from vkc_up.robots.reach import base_ring

        self.s = session
        self.joints = list(joints)
        reach, tcp = robot_reach(session.task.robot.model)
        pos = np.asarray(target.position, float)
        if target.link == session.ee_link:
            self.target, slack = pos + quat_to_matrix(target.orientation) @ tcp, 0.0
        else:
            self.target, slack = pos, float(np.linalg.norm(tcp))
        r_lo, r_hi = base_ring(self.target, reach)
        self.r_lo, self.r_hi = max(0.0, r_lo - slack), r_hi + slack
        self.reach = r_hi
        self.bounds = dict(bounds or {})
        self.radius = self._base_radius()
        self.footprints = self._footprints()
        self.stats = SeedStats()
        self.slack = dict(zip(session.base_joints, BASE_SLACK))

    def _base_radius(self) -> float:
        """Half the smaller horizontal extent of the robot's base (the links rigid with its root),
        measured with the base at yaw 0 (a world AABB of a turned base is larger)."""
        import pybullet as pb

        w, b = self.s.world, self.s.body
        root = min(i for i, ref in b.link_refs.items() if ref.owner == "robot")
        saved = w.get_q(b, self.s.base_joints)
        try:
            w.set_q(b, dict.fromkeys(self.s.base_joints, 0.0))
            boxes = [pb.getAABB(b.uid, i, physicsClientId=w.cid) for i in b.rigid_group(root)]
        finally:
            w.set_q(b, saved)
        lo = np.min([x[0] for x in boxes], axis=0)
        hi = np.max([x[1] for x in boxes], axis=0)
        return float(min(hi[0] - lo[0], hi[1] - lo[1]) / 2)

    def _footprints(self) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Every rigid body that reaches down to the base's height: its box in its own frame,
        padded by the base radius in x and y, and that frame. Articulated bodies are left to the
        collision check: the box of an opened cabinet covers the floor in front of it, where the
        robot must stand to reach inside."""
        out = []
        w = self.s.world
        for name, body in w.bodies.items():
            if name == self.s.body.name or body.joints:
                continue
            if w.aabb(name)[0][2] > FOOTPRINT_HEIGHT:  # above the base (a shelf): the arm's business
                continue
            lo, hi, pos, rot = w.local_aabb(name)
            pad = np.array([self.radius, self.radius, 0.0])
            out.append((lo - pad, hi + pad, pos, rot))
        return out

    def outside_footprints(self, xy: np.ndarray) -> bool:
        """The base position ``xy`` (at the base's height) is outside every padded footprint."""
        p = np.array([xy[0], xy[1], FOOTPRINT_HEIGHT / 2])
        for lo, hi, pos, rot in self.footprints:
            local = rot.T @ (p - pos)
            if np.all(local[:2] >= lo[:2]) and np.all(local[:2] <= hi[:2]):
                return False
        return True

    def _in_bounds(self, base: Sequence[float]) -> bool:
        return all(n not in self.bounds or self.bounds[n][0] <= v <= self.bounds[n][1]
                   for n, v in zip(self.s.base_joints, base))

    def _draw_base(self, rng: np.random.Generator) -> np.ndarray:
        r = rng.uniform(self.r_lo, self.r_hi)
        phi = rng.uniform(-math.pi, math.pi)
        xy = self.target[:2] + r * np.array([math.cos(phi), math.sin(phi)])
        yaw = math.atan2(-math.sin(phi), -math.cos(phi)) + rng.uniform(-math.pi / 4, math.pi / 4)
        return np.array([xy[0], xy[1], (yaw + math.pi) % (2 * math.pi) - math.pi])

    def _free(self, q: Mapping[str, float]) -> bool:
        """The posture ``q`` (the solved joints) is collision-free; the world is left as it was."""
        w, b = self.s.world, self.s.body
        saved = w.get_q(b, self.joints)
        try:
            w.set_q(b, q)
            return not w.in_collision()
        finally:
            w.set_q(b, saved)

    def __call__(self, rng: np.random.Generator, arm_seed: Mapping[str, float]) -> dict[str, float] | None:
        """A seed: a base on the reach ring, outside the footprints, facing the target, with
        the current arm (or ``arm_seed`` if that collides: the current posture is usually a
        tidy one the DLS converges from), the whole posture collision-free;
        None after :data:`SEED_TRIES` rejected candidates."""
        cur = self.s.world.get_q(self.s.body, self.joints)
        for _ in range(SEED_TRIES):
            base = self._draw_base(rng)
            if not self._in_bounds(base):
                self.stats.rejected["outside the seed box"] += 1
                continue
            if not self.outside_footprints(base[:2]):
                self.stats.rejected["base in an obstacle's footprint"] += 1
                continue
            bq = dict(zip(self.s.base_joints, map(float, base)))
            for arm in (cur, arm_seed):
                q = {**{n: float(arm[n]) for n in self.joints if n in arm}, **bq}
                if self._free(q):
                    self.stats.seeds += 1
                    return {**cur, **q}
            self.stats.rejected["posture in collision"] += 1
        return None

    def closest_free(self, rng: np.random.Generator, samples: int = 400, beyond: float = 1.5) -> float | None:
        """The smallest horizontal distance from the target at which a base (current arm) is
        collision-free, over ``samples`` positions up to ``reach + beyond`` (None if none is)."""
        cur = self.s.world.get_q(self.s.body, self.joints)
        best = None
        for _ in range(samples):
            r = rng.uniform(0.0, self.r_hi + beyond)
            if best is not None and r >= best:
                continue
            phi = rng.uniform(-math.pi, math.pi)
            xy = self.target[:2] + r * np.array([math.cos(phi), math.sin(phi)])
            if not self.outside_footprints(xy):
                continue
            yaw = math.atan2(-math.sin(phi), -math.cos(phi))
            if self._free({**cur, **dict(zip(self.s.base_joints, (xy[0], xy[1], yaw)))}):
                best = r
        return best

    def unreachable_reason(self, rng: np.random.Generator) -> str | None:
        """The one-line reason when no collision-free base lies within reach, else None."""
        closest = self.closest_free(rng)
        x, y, z = self.target
        where = f"({x:.2f}, {y:.2f}, {z:.2f})"
        if closest is None:
            return f"no collision-free base pose reaches {where}: none within {self.r_hi + 1.5:.2f} m"
        if closest > self.r_hi:
            return (f"no collision-free base pose reaches {where} within {self.r_hi:.2f} m: "
                    f"closest {closest:.2f} m")
        return None


def gives_base_poses(task) -> bool:
    """The task names base poses (a place's or a joint state's pre-sampled ``base``)."""
    return any(p.base is not None for p in task.places) or \
        any(st.base is not None for o in task.objects for st in o.states)


def make_seeder(session, joints: Sequence[str], target, rng: np.random.Generator,
                bounds: Mapping[str, tuple[float, float]] | None = None) -> tuple[BaseSeeder | None, str]:
    """A :class:`BaseSeeder`, or ``(None, reason)`` when the target is out of reach: its height is
    outside the reach model's, or no collision-free base stands within the reach ring (measured at
    once, so an unreachable target costs no IK iterations)."""
    try:
        seeder = BaseSeeder(session, joints, target, bounds)
    except RobotError as err:
        return None, str(err)
    why = seeder.unreachable_reason(rng)
    return (None, why) if why else (seeder, "")
