"""A PyBullet collision world in DIRECT mode: bodies, configurations by joint name, collision checks.

The world holds the bodies of one scene: the current VKC (robot on its virtual base, plus any attached
object), the objects not attached, and the static obstacles. It answers the questions a motion planner
asks: is this configuration collision-free (discrete check over every pair that may collide, filtered
by a *derived* :class:`~vkc_up.motion.acm.AllowedCollisions`), which pairs are closer than a margin
and how close, and is the straight joint-space motion between two configurations collision-free (continuous
check at a resolution bounded in the workspace, see :meth:`World.motion_steps`).

No dynamics are simulated: joint values are set with ``resetJointState`` and Bullet's collision
pipeline (``performCollisionDetection``) is run on demand.

The pieces: :mod:`~vkc_up.motion.body_registry` (the client, its named and parked bodies),
:mod:`~vkc_up.motion.bodies` (one body's link and joint tables), :mod:`~vkc_up.motion.pair_filters`
(Bullet's pair filter kept equal to the allowed-collision list), :mod:`~vkc_up.motion.acm_derivation`
(which pairs may touch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping, Sequence

import numpy as np
import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.motion import acm_derivation
from vkc_up.motion.acm import LinkRef
from vkc_up.motion.bodies import Body, joint_values, link_frame, reset_joints
from vkc_up.motion.body_registry import BodyRegistry, c_output_silenced
from vkc_up.motion.budget import WorkMeter

__all__ = ["Body", "Contact", "World", "WorldOptions", "c_output_silenced", "dense_path_contacts",
           "describe_contacts", "interpolate_path"]


@dataclass
class WorldOptions:
    """Options of a :class:`World`.

    Attributes:
        margin: signed distance (m) below which two links count as colliding. 0 = touching is allowed,
            penetration is not. Must be smaller than ``contact_threshold``.
        touch_tolerance: extra penetration (m) accepted for pairs that touch at scene build.
        motion_resolution: bound (m) on how far any point of any moving link may travel between two
            states checked by :meth:`World.check_motion`. 1 cm cannot step through a 2 cm obstacle.
        contact_threshold: Bullet's contact-breaking threshold (m): pairs closer than this are reported
            by the collision pipeline, so margins up to this value are honoured.
        always_collision_samples: random robot configurations used to find always-colliding pairs.
    """

    margin: float = 0.0
    touch_tolerance: float = 0.001
    motion_resolution: float = 0.01
    contact_threshold: float = 0.02
    always_collision_samples: int = 100


@dataclass
class Contact:
    """One colliding pair: the two links and their signed distance (negative = penetration).

    ``body_a``/``link_a`` etc. are PyBullet ids for local use (e.g. a repulsion step): ``point_a`` and
    ``point_b`` are the closest points in the world, ``normal`` points from B towards A.
    """

    a: LinkRef
    b: LinkRef
    distance: float
    body_a: int = -1
    link_a: int = -1
    body_b: int = -1
    link_b: int = -1
    point_a: tuple = ()
    point_b: tuple = ()
    normal: tuple = ()

    def __str__(self) -> str:
        return f"{self.a} <-> {self.b} ({self.distance * 1000:.1f} mm)"


def describe_contacts(contacts: Sequence[Contact], limit: int = 3) -> str:
    """At most ``limit`` contacts, deepest first, and how many more: a reason stays one short line
    however many pairs collide."""
    shown = sorted(contacts, key=lambda c: c.distance)[:limit]
    more = len(contacts) - len(shown)
    return "; ".join(map(str, shown)) + (f"; and {more} more" if more > 0 else "")


class World(BodyRegistry):
    """A PyBullet DIRECT world with named bodies (:class:`~vkc_up.motion.body_registry.BodyRegistry`)
    and derived allowed collisions: configurations by joint name, collision queries, continuous checks.

    Args:
        options: :class:`WorldOptions`; defaults if omitted.
    """

    def __init__(self, options: WorldOptions | None = None) -> None:
        self.options = options or WorldOptions()
        if self.options.margin >= self.options.contact_threshold:
            raise MotionError(
                f"world: margin {self.options.margin} must be below contact_threshold "
                f"{self.options.contact_threshold}")
        super().__init__(self.options.contact_threshold)
        #: evaluations done in this world (the searches' budgets count them, see motion.budget)
        self.meter = WorkMeter()

    def __enter__(self) -> "World":
        return self

    # ------------------------------------------------------------------ configurations
    def set_q(self, body: str | Body, q: Mapping[str, float]) -> None:
        """Set joint values by name (other joints keep their values).

        Raises:
            MotionError: a name is not a movable joint of the body.
        """
        b = body if isinstance(body, Body) else self.body(body)
        for name in q:
            if name not in b.joints:
                raise MotionError(f"world: body {b.name!r} has no movable joint {name!r}")
        reset_joints(self.cid, b, list(q), [float(v) for v in q.values()])

    def set_q_array(self, body: Body, names: Sequence[str], values: Sequence[float]) -> None:
        """Fast path of :meth:`set_q` for planners (names must be valid)."""
        if len(values) != len(names):
            raise MotionError(f"world: {len(values)} values for {len(names)} joints of {body.name!r}")
        reset_joints(self.cid, body, names, values)

    def get_q(self, body: str | Body, names: Sequence[str] | None = None) -> dict[str, float]:
        """Joint values by name (all movable joints if ``names`` is None)."""
        b = body if isinstance(body, Body) else self.body(body)
        names = list(b.joints) if names is None else names
        for n in names:
            if n not in b.joints:
                raise MotionError(f"world: body {b.name!r} has no movable joint {n!r}")
        return joint_values(self.cid, b, names)

    def save(self) -> dict[str, dict[str, float]]:
        """Joint values of every body (restore them with :meth:`restore`)."""
        return {n: self.get_q(b) for n, b in self.bodies.items()}

    def restore(self, saved: Mapping[str, Mapping[str, float]]) -> None:
        """Restore joint values saved by :meth:`save` (bodies since removed are skipped)."""
        for n, q in saved.items():
            if n in self.bodies:
                self.set_q(n, q)

    def link_pose(self, body: str | Body, link: str | int) -> tuple[np.ndarray, np.ndarray]:
        """World pose (position, quaternion xyzw) of a link's URDF frame at the current values."""
        b = body if isinstance(body, Body) else self.body(body)
        idx = link if isinstance(link, int) else b.link_index.get(link)
        if idx is None:
            raise MotionError(f"world: body {b.name!r} has no link {link!r}")
        return link_frame(self.cid, b.uid, idx)

    # ------------------------------------------------------------------ allowed collisions
    def derive_acm(self, robot: str | None = None, rng: np.random.Generator | None = None) -> None:
        """Derive the allowed-collision rules from the loaded bodies (see :mod:`vkc_up.motion.acm`).

        Adds, for every body: pairs inside one rigid group and across each movable joint
        (disabled, :meth:`add_kinematic_pairs`); for ``robot``: pairs in contact in every one of
        ``always_collision_samples`` random configurations (disabled); for every other body, and
        between links of different bodies that are not the robot: pairs touching now get a
        tolerance (they may stay in contact as deep as now, not deeper).
        """
        acm_derivation.derive_acm(self, robot, rng)

    def add_kinematic_pairs(self, b: Body) -> None:
        """Disable the pairs of body ``b`` that the kinematics says must touch or never move apart.

        * ``rigid``: links joined by fixed joints only (one rigid group) never move relative to
          each other;
        * ``adjacent``: across a movable joint, every link of the child's rigid group against every
          link of the parent's rigid group (the joint's housing overlaps its neighbours).
        """
        acm_derivation.add_kinematic_pairs(self, b)

    def rebuild_kinematic_pairs(self) -> None:
        """Recompute the ``rigid`` and ``adjacent`` pairs of every body (after a chain changed)."""
        acm_derivation.rebuild_kinematic_pairs(self)

    # ------------------------------------------------------------------ queries
    def contacts(self, margin: float | None = None, first: bool = False) -> list[Contact]:
        """Colliding pairs at the current joint values (allowed pairs excluded).

        Args:
            margin: signed-distance threshold (default ``options.margin``).
            first: stop at the first colliding pair.
        """
        self.meter.tick()
        m = self.options.margin if margin is None else margin
        c = self.cid
        if m > 0:
            points = self._closest_points(m)
        else:
            pb.performCollisionDetection(physicsClientId=c)
            points = pb.getContactPoints(physicsClientId=c)
        out: list[Contact] = []
        measured: dict = {}
        by_uid = self.by_uid
        acm = self.acm
        for cp in points:
            d = cp[8]
            if d >= m:
                continue
            ba, bb = by_uid.get(cp[1]), by_uid.get(cp[2])
            if ba is None or bb is None:
                continue
            if ba is bb and not ba.self_collision:
                continue
            ra, rb = ba.link_refs[cp[3]], bb.link_refs[cp[4]]
            if acm.is_disabled(ra, rb) or d >= acm.threshold(ra, rb, m):
                continue
            if m <= 0:
                cp = self._measured_again(cp, measured)
                if cp is None or cp[8] >= acm.threshold(ra, rb, m):
                    continue
                d = cp[8]
            out.append(Contact(ra, rb, d, cp[1], cp[3], cp[2], cp[4], cp[5], cp[6], cp[7]))
            if first:
                return out
        return out

    def _measured_again(self, cp, measured: dict):
        """The deepest point of ``cp``'s link pair, measured at the current poses, or None if apart.

        Bullet keeps contact manifolds between queries and only refreshes their stored points: a link
        that moved along the contact normal keeps a stale penetration (centimetres past where the shapes
        separated, depending on which states were checked before). So every penetrating pair the
        manifolds name is measured afresh, once per call."""
        key = (cp[1], cp[3], cp[2], cp[4])
        if key not in measured:
            fresh = pb.getClosestPoints(cp[1], cp[2], 0.0, cp[3], cp[4], physicsClientId=self.cid)
            measured[key] = min(fresh, key=lambda p: p[8]) if fresh else None
        return measured[key]

    def _closest_points(self, m: float) -> list:
        """Closest points closer than ``m`` for every body pair that can move relative to the other.

        Bullet's contact pipeline reports penetrations only, so positive margins use
        ``getClosestPoints`` body pair by body pair (slower, exact)."""
        bodies = list(self.bodies.values())
        pts: list = []
        for i, ba in enumerate(bodies):
            if ba.self_collision:
                pts.extend(pb.getClosestPoints(ba.uid, ba.uid, m, physicsClientId=self.cid))
            for bb in bodies[i + 1:]:
                if not ba.joints and not bb.joints:
                    continue
                pts.extend(pb.getClosestPoints(ba.uid, bb.uid, m, physicsClientId=self.cid))
        return pts

    def aabb(self, body: str | Body) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box ``(lo, hi)`` of all of a body's links at its current values."""
        b = body if isinstance(body, Body) else self.body(body)
        boxes = [pb.getAABB(b.uid, i, physicsClientId=self.cid) for i in b.link_refs]
        lo = np.min([np.asarray(x[0]) for x in boxes], axis=0)
        hi = np.max([np.asarray(x[1]) for x in boxes], axis=0)
        return lo, hi

    def local_aabb(self, body: str | Body) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(lo, hi, position, rotation matrix)``: the body's bounding box in its base frame (a
        rotated table's own box, not the larger world-aligned one) and that frame in the world."""
        b = body if isinstance(body, Body) else self.body(body)
        pos, quat = pb.getBasePositionAndOrientation(b.uid, physicsClientId=self.cid)
        pb.resetBasePositionAndOrientation(b.uid, (0, 0, 0), (0, 0, 0, 1), physicsClientId=self.cid)
        try:
            lo, hi = self.aabb(b)
        finally:
            pb.resetBasePositionAndOrientation(b.uid, pos, quat, physicsClientId=self.cid)
        rot = np.asarray(pb.getMatrixFromQuaternion(quat), float).reshape(3, 3)
        return lo, hi, np.asarray(pos, float), rot

    def in_collision(self, margin: float | None = None) -> bool:
        """True if any pair that may collide is closer than the margin."""
        return bool(self.contacts(margin, first=True))

    # ------------------------------------------------------------------ continuous checks
    def motion_steps(self, body: Body, names: Sequence[str], qa: np.ndarray, qb: np.ndarray,
                     resolution: float | None = None) -> int:
        """Number of equal sub-steps so that no point moves more than ``resolution`` per step.

        For a straight joint-space segment, a point's displacement is bounded by
        ``sum_j |dq_j| * lever_j`` (revolute: lever = distance bound to the axis; prismatic: 1).
        """
        res = resolution or self.options.motion_resolution
        lev = np.array([body.lever[n] for n in names])
        bound = float(np.sum(np.abs(np.asarray(qb) - np.asarray(qa)) * lev))
        return max(1, int(math.ceil(bound / res)))

    def check_motion(self, body: Body, names: Sequence[str], qa: Sequence[float],
                     qb: Sequence[float], resolution: float | None = None,
                     check_start: bool = False) -> bool:
        """True if the straight segment ``qa -> qb`` is collision-free at the workspace resolution.

        States are checked in bisection order (coarse to fine) so that collisions are found early.
        The end state ``qb`` is always checked; ``qa`` only if ``check_start``.
        """
        qa, qb = np.asarray(qa, float), np.asarray(qb, float)
        n = self.motion_steps(body, names, qa, qb, resolution)
        order = _bisection_order(n)
        if check_start:
            order = (0, *order)
        for k in order:
            self.set_q_array(body, names, qa + (qb - qa) * (k / n))
            if self.in_collision():
                return False
        return True



@lru_cache(maxsize=512)
def _bisection_order(n: int) -> tuple[int, ...]:
    """Indices 1..n, the end first, then midpoints of ever finer halvings (cached: planners ask
    for the same few lengths thousands of times)."""
    out = [n]
    seen = {0, n}
    segs = [(0, n)]
    while segs:
        nxt = []
        for a, b in segs:
            if b - a > 1:
                m = (a + b) // 2
                if m not in seen:
                    out.append(m)
                    seen.add(m)
                nxt.append((a, m))
                nxt.append((m, b))
        segs = nxt
    return tuple(out)


def interpolate_path(path: np.ndarray, max_step: float) -> np.ndarray:
    """Resample a joint path so that no joint moves more than ``max_step`` between rows."""
    path = np.asarray(path, float)
    if len(path) < 2:
        return path.copy()
    rows = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(math.ceil(float(np.max(np.abs(b - a))) / max_step)))
        for k in range(1, n + 1):
            rows.append(a + (b - a) * (k / n))
    return np.array(rows)


def dense_path_contacts(world: World, body: Body, names: Sequence[str], path: np.ndarray,
                        lin_step: float = 0.01, ang_step: float = 0.01) -> list[tuple[int, Contact]]:
    """Independent dense re-check: every row and sub-steps of <= 1 cm / 0.01 rad per joint.

    The body's joint values are restored afterwards. Returns (row index, contact) for every colliding sub-state found (empty = the path is free).
    """
    steps = np.array([lin_step if body.joint_type[n] == "prismatic" else ang_step for n in names])
    bad: list[tuple[int, Contact]] = []
    path = np.asarray(path, float)
    saved = world.get_q(body)
    try:
        for i in range(len(path)):
            a = path[max(i - 1, 0)]
            b = path[i]
            n = max(1, int(math.ceil(float(np.max(np.abs(b - a) / steps)))))
            for k in range(1, n + 1) if i else [0]:
                world.set_q_array(body, names, a + (b - a) * (k / n))
                cs = world.contacts(first=True)
                if cs:
                    bad.append((i, cs[0]))
                    break
    finally:
        world.set_q(body, saved)
    return bad

