"""A PyBullet collision world in DIRECT mode: bodies, configurations by joint name, collision checks.

The world holds the bodies of one scene: the current VKC (robot on its virtual base, plus any attached
object), the objects not attached, and the static obstacles. It answers the questions a motion planner
asks: is this configuration collision-free (discrete check over every pair that may collide, filtered
by a *derived* :class:`~vkc_up.motion.acm.AllowedCollisions`), what is the signed distance between two
links, and is the straight joint-space motion between two configurations collision-free (continuous
check at a resolution bounded in the workspace, see :meth:`World.motion_steps`).

No dynamics are simulated: joint values are set with ``resetJointState`` and Bullet's collision
pipeline (``performCollisionDetection``) is run on demand.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Mapping, Sequence

import numpy as np
import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.kinematics import adjacency
from vkc_up.kinematics.tree import Mimic
from vkc_up.motion.acm import AllowedCollisions, LinkRef
from vkc_up.motion.budget import WorkMeter

_FIXED = pb.JOINT_FIXED
_REVOLUTE = pb.JOINT_REVOLUTE
_PRISMATIC = pb.JOINT_PRISMATIC
#: height (m) below which parked bodies wait, far from any scene and camera
_PARKING_Z = -1000.0


@contextmanager
def c_output_silenced() -> Iterator[None]:
    """Point file descriptors 1 and 2 at /dev/null (PyBullet prints from C there directly)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])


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


@dataclass
class Body:
    """A body loaded into the world, with its link and joint tables (indices stay inside this class).

    Attributes:
        name: body name in the world.
        uid: PyBullet body unique id.
        link_refs: PyBullet link index (-1 = base) -> :class:`LinkRef`.
        link_index: link name in this body's URDF -> PyBullet index.
        joints: movable joint name -> PyBullet joint index, in URDF order.
        joint_type: movable joint name -> ``"revolute"`` or ``"prismatic"``.
        limits: movable joint name -> (lower, upper).
        parent: link index -> parent link index (-1 = base; the base has no entry).
        lever: movable joint name -> bound on the distance from its axis of any point it moves (m);
            1.0 for prismatic joints (displacement per metre of travel).
        self_collision: whether links of this body are checked against each other.
        mimic: mimic joint name -> (PyBullet joint index, :class:`~vkc_up.kinematics.tree.Mimic`);
            PyBullet loads a mimic joint as an independent one, so :meth:`World.set_q` and
            :meth:`World.set_q_array` move it with its driver; it is not in ``joints``.
    """

    name: str
    uid: int
    link_refs: dict[int, LinkRef]
    link_index: dict[str, int]
    joints: dict[str, int]
    joint_type: dict[str, str]
    limits: dict[str, tuple[float, float]]
    parent: dict[int, int]
    child_joint_type: dict[int, int] = field(default_factory=dict)
    lever: dict[str, float] = field(default_factory=dict)
    self_collision: bool = False
    dof_order: list[str] = field(default_factory=list)
    mimic: dict[str, tuple[int, Mimic]] = field(default_factory=dict)
    _index_cache: dict = field(default_factory=dict, repr=False)

    def followers(self, names: Sequence[str]) -> list[tuple[int, int, Mimic]]:
        """``(PyBullet index, position in names, mimic)`` of the mimic joints driven by ``names``."""
        pos = {n: i for i, n in enumerate(names)}
        return [(idx, pos[m.joint], m) for idx, m in self.mimic.values() if m.joint in pos]

    def rigid_group(self, link: int) -> set[int]:
        """Links joined to ``link`` by fixed joints only (including ``link``)."""
        return set(adjacency.rigid_groups(self.tree_joints(), [link])[link])

    def tree_joints(self) -> dict[int, tuple[int, bool]]:
        """``{child link: (parent link, fixed)}``, the tree as :mod:`vkc_up.kinematics.adjacency` takes it."""
        return {child: (par, self.child_joint_type[child] == _FIXED) for child, par in self.parent.items()}


class World:
    """A PyBullet DIRECT world with named bodies and derived allowed collisions.

    Args:
        options: :class:`WorldOptions`; defaults if omitted.
    """

    def __init__(self, options: WorldOptions | None = None) -> None:
        self.options = options or WorldOptions()
        if self.options.margin >= self.options.contact_threshold:
            raise MotionError(
                f"world: margin {self.options.margin} must be below contact_threshold "
                f"{self.options.contact_threshold}")
        self.cid = pb.connect(pb.DIRECT)
        pb.setPhysicsEngineParameter(contactBreakingThreshold=self.options.contact_threshold,
                                     physicsClientId=self.cid)
        self.bodies: dict[str, Body] = {}
        self.acm = AllowedCollisions()
        self._by_uid: dict[int, Body] = {}
        self._filtered: set[tuple[int, int, int, int]] = set()
        self._parked: dict[int, set] = {}  # parked body uid -> its own pair filters (see park)
        self._parkings = 0
        #: evaluations done in this world (the searches' budgets count them, see motion.budget)
        self.meter = WorkMeter()

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Disconnect the PyBullet client (the world is unusable afterwards)."""
        if self.cid is not None and pb.isConnected(self.cid):
            pb.disconnect(self.cid)
        self.cid = None

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    # ------------------------------------------------------------------ bodies
    def add_urdf(self, name: str, path: str, *, position: Sequence[float] = (0, 0, 0),
                 orientation: Sequence[float] = (0, 0, 0, 1), fixed: bool = True,
                 owner: str | None = None, link_owners: Mapping[str, LinkRef] | None = None,
                 self_collision: bool = False) -> Body:
        """Load a URDF as body ``name``.

        Args:
            name: body name (unique in the world).
            path: URDF file.
            position: base position in the world (m).
            orientation: base quaternion (x, y, z, w).
            fixed: fix the base to the world.
            owner: owner of every link (default ``name``); ignored for links in ``link_owners``.
            link_owners: link name in this URDF -> :class:`LinkRef` (for an exported VKC whose links
                come from the robot and from objects).
            self_collision: check this body's links against each other.

        Raises:
            MotionError: name taken, or PyBullet cannot load the file.
        """
        if name in self.bodies:
            raise MotionError(f"world: a body named {name!r} is already loaded")
        flags = pb.URDF_USE_SELF_COLLISION if self_collision else 0
        try:  # PyBullet warns from C on stdout / stderr for every frame link without inertia
            with c_output_silenced():
                uid = pb.loadURDF(str(path), basePosition=list(position),
                                  baseOrientation=list(orientation), useFixedBase=fixed, flags=flags,
                                  physicsClientId=self.cid)
        except pb.error as err:
            raise MotionError(f"world: cannot load URDF {path} for body {name!r}: {err}") from None
        from vkc_up.errors import UrdfError
        from vkc_up.kinematics.urdf_io import read_mimic

        try:
            mimic = read_mimic(path)
        except UrdfError as err:
            raise MotionError(f"world: {err}") from None
        return self._index_body(name, uid, owner or name, link_owners or {}, self_collision, mimic=mimic)

    def add_box(self, name: str, half_extents: Sequence[float], position: Sequence[float],
                orientation: Sequence[float] = (0, 0, 0, 1)) -> Body:
        """Add a static box obstacle (one link named ``name``, owner ``name``)."""
        if name in self.bodies:
            raise MotionError(f"world: a body named {name!r} is already loaded")
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half_extents),
                                      physicsClientId=self.cid)
        uid = pb.createMultiBody(0, col, basePosition=list(position),
                                 baseOrientation=list(orientation), physicsClientId=self.cid)
        return self._index_body(name, uid, name, {}, False, base_name=name)

    def _index_body(self, name: str, uid: int, owner: str, link_owners: Mapping[str, LinkRef],
                    self_collision: bool, base_name: str | None = None,
                    mimic: Mapping[str, Mimic] | None = None) -> Body:
        c = self.cid
        base = base_name or pb.getBodyInfo(uid, physicsClientId=c)[0].decode()
        refs = {-1: link_owners.get(base, LinkRef(owner, base))}
        link_index = {base: -1}
        joints: dict[str, int] = {}
        jtype: dict[str, str] = {}
        limits: dict[str, tuple[float, float]] = {}
        parent: dict[int, int] = {}
        cjt: dict[int, int] = {}
        followers: dict[str, tuple[int, Mimic]] = {}
        for j in range(pb.getNumJoints(uid, physicsClientId=c)):
            info = pb.getJointInfo(uid, j, physicsClientId=c)
            jname, t, lo, hi = info[1].decode(), info[2], info[8], info[9]
            lname = info[12].decode()
            refs[j] = link_owners.get(lname, LinkRef(owner, lname))
            link_index[lname] = j
            parent[j] = info[16]
            cjt[j] = t
            if jname in (mimic or {}) and t in (_REVOLUTE, _PRISMATIC):
                followers[jname] = (j, mimic[jname])
            elif t in (_REVOLUTE, _PRISMATIC):
                joints[jname] = j
                jtype[jname] = "revolute" if t == _REVOLUTE else "prismatic"
                if hi < lo:  # continuous joints come with lower > upper in PyBullet
                    lo, hi = -math.pi, math.pi
                limits[jname] = (float(lo), float(hi))
            elif t != _FIXED:
                raise MotionError(
                    f"world: body {name!r} joint {jname!r} has an unsupported type {t} "
                    "(only fixed, revolute, prismatic)")
        body = Body(name, uid, refs, link_index, joints, jtype, limits, parent, cjt,
                    self_collision=self_collision, dof_order=list(joints), mimic=followers)
        self.bodies[name] = body
        self._by_uid[uid] = body
        body.lever = self._levers(body)
        self._sync_filters()
        return body

    def remove(self, name: str) -> None:
        """Remove body ``name`` from the world."""
        body = self.body(name)
        pb.removeBody(body.uid, physicsClientId=self.cid)
        del self.bodies[name]
        del self._by_uid[body.uid]
        self._filtered = {f for f in self._filtered if body.uid not in (f[0], f[1])}

    def park(self, name: str) -> Body:
        """Take body ``name`` out of the scene but keep it loaded, to :meth:`unpark` it later
        instead of loading its URDF again.

        A parked body is in no query (contacts, distances, :attr:`bodies`, the allowed-collision
        filters) and waits far below the scene. Only a body whose base frame is the world origin can
        be parked (an exported VKC, root ``world``): PyBullet keeps a base pose that is reset in
        single precision, and the origin is the one pose that survives that exactly.

        Raises:
            MotionError: the body's base is not at the origin.
        """
        body = self.body(name)
        c = self.cid
        if pb.getBasePositionAndOrientation(body.uid, physicsClientId=c) != ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)):
            raise MotionError(f"world: body {name!r} is not based at the origin and cannot be parked")
        # Bullet keeps a parked body's pair filters: those against other bodies are switched back
        # on now; its own pairs stay filtered and go back on the books at unpark, where
        # _sync_filters switches on any the allowed-collision list no longer disables
        own = set()
        for key in [f for f in self._filtered if body.uid in (f[0], f[1])]:
            ua, ub, la, lb = key
            if ua == ub:
                own.add(key)
            elif ua in self._by_uid and ub in self._by_uid:
                pb.setCollisionFilterPair(ua, ub, la, lb, 1, physicsClientId=c)
            self._filtered.discard(key)
        del self.bodies[name]
        del self._by_uid[body.uid]
        self._parked[body.uid] = own
        self._parkings += 1  # each at its own place, so that parked bodies never touch
        pb.resetBasePositionAndOrientation(body.uid, (0.0, 0.0, _PARKING_Z - 10.0 * self._parkings),
                                           (0.0, 0.0, 0.0, 1.0), physicsClientId=c)
        return body

    def unpark(self, body: Body, name: str) -> Body:
        """Put a :meth:`park`-ed body back into the scene as ``name``, at the origin; its joint
        values are those it was parked with (set them)."""
        if body.uid not in self._parked:
            raise MotionError(f"world: body {body.name!r} is not parked")
        if name in self.bodies:
            raise MotionError(f"world: a body named {name!r} is already loaded")
        own = self._parked.pop(body.uid)
        pb.resetBasePositionAndOrientation(body.uid, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0),
                                           physicsClientId=self.cid)
        body.name = name
        self.bodies[name] = body
        self._by_uid[body.uid] = body
        self._filtered |= own
        self._sync_filters()
        return body

    def discard_parked(self, body: Body) -> None:
        """Remove a parked body from PyBullet for good."""
        if body.uid in self._parked:
            del self._parked[body.uid]
            pb.removeBody(body.uid, physicsClientId=self.cid)

    def body(self, name: str) -> Body:
        """The body called ``name``; MotionError if there is none."""
        try:
            return self.bodies[name]
        except KeyError:
            raise MotionError(f"world: no body named {name!r} (have {sorted(self.bodies)})") from None

    def find_link(self, ref: LinkRef) -> tuple[Body, int]:
        """The body and link index holding ``ref`` (wherever it currently lives)."""
        for body in self.bodies.values():
            for idx, r in body.link_refs.items():
                if r == ref:
                    return body, idx
        raise MotionError(f"world: no link {ref} in any body")

    def refs_of_owner(self, owner: str) -> list[LinkRef]:
        """Every link owned by ``owner`` across all bodies."""
        return [r for b in self.bodies.values() for r in b.link_refs.values() if r.owner == owner]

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
        if q:
            names, values = list(q), [float(v) for v in q.values()]
            idx = [b.joints[n] for n in names]
            for i, k, m in b.followers(names):
                idx.append(i)
                values.append(float(m.value(values[k])))
            pb.resetJointStatesMultiDof(b.uid, idx, [[v] for v in values], physicsClientId=self.cid)

    def set_q_array(self, body: Body, names: Sequence[str], values: Sequence[float]) -> None:
        """Fast path of :meth:`set_q` for planners (names must be valid)."""
        key = tuple(names)
        if len(values) != len(key):
            raise MotionError(f"world: {len(values)} values for {len(key)} joints of {body.name!r}")
        cached = body._index_cache.get(key)
        if cached is None:
            cached = body._index_cache[key] = ([body.joints[n] for n in names], body.followers(key))
        idx, followers = cached
        vals = [[float(v)] for v in values]
        if followers:
            idx = idx + [i for i, _, _ in followers]
            vals += [[float(m.value(float(values[k])))] for _, k, m in followers]
        pb.resetJointStatesMultiDof(body.uid, idx, vals, physicsClientId=self.cid)

    def get_q(self, body: str | Body, names: Sequence[str] | None = None) -> dict[str, float]:
        """Joint values by name (all movable joints if ``names`` is None)."""
        b = body if isinstance(body, Body) else self.body(body)
        names = list(b.joints) if names is None else names
        for n in names:
            if n not in b.joints:
                raise MotionError(f"world: body {b.name!r} has no movable joint {n!r}")
        if not names:
            return {}
        states = pb.getJointStates(b.uid, [b.joints[n] for n in names], physicsClientId=self.cid)
        return {n: st[0] for n, st in zip(names, states)}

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
        return self._frame(b.uid, idx)

    def _frame(self, uid: int, idx: int) -> tuple[np.ndarray, np.ndarray]:
        c = self.cid
        if idx == -1:
            pos, orn = pb.getBasePositionAndOrientation(uid, physicsClientId=c)
            dyn = pb.getDynamicsInfo(uid, -1, physicsClientId=c)
            ipos, iorn = pb.invertTransform(dyn[3], dyn[4])
            pos, orn = pb.multiplyTransforms(pos, orn, ipos, iorn)
        else:
            st = pb.getLinkState(uid, idx, computeForwardKinematics=True, physicsClientId=c)
            pos, orn = st[4], st[5]
        return np.asarray(pos, float), np.asarray(orn, float)

    # ------------------------------------------------------------------ allowed collisions
    def derive_acm(self, robot: str | None = None, rng: np.random.Generator | None = None) -> None:
        """Derive the allowed-collision rules from the loaded bodies (see :mod:`vkc_up.motion.acm`).

        Adds, for every body: pairs inside one rigid group and across each movable joint
        (disabled, :meth:`add_kinematic_pairs`); for ``robot``: pairs in contact in every one of
        ``always_collision_samples`` random configurations (disabled); for every other body, and
        between links of different bodies that are not the robot: pairs touching now get a
        tolerance (they may stay in contact as deep as now, not deeper).
        """
        for b in self.bodies.values():
            self.add_kinematic_pairs(b)
        if robot is not None:
            self._always_colliding(self.body(robot), rng or np.random.default_rng(0))
        others = [b for n, b in self.bodies.items() if n != robot]
        tol = self.options.touch_tolerance
        for ba in others:  # links of one object touching each other at the start
            for cp in pb.getClosestPoints(ba.uid, ba.uid, self.options.contact_threshold,
                                          physicsClientId=self.cid):
                ra, rb = ba.link_refs[cp[3]], ba.link_refs[cp[4]]
                if cp[8] < self.options.margin and not self.acm.is_disabled(ra, rb):
                    self.acm.tolerate(ra, rb, cp[8] - tol)
        for i, ba in enumerate(others):
            for bb in others[i + 1:]:
                for cp in pb.getClosestPoints(ba.uid, bb.uid, self.options.contact_threshold,
                                              physicsClientId=self.cid):
                    ra, rb = ba.link_refs[cp[3]], bb.link_refs[cp[4]]
                    if cp[8] < self.options.margin:
                        self.acm.tolerate(ra, rb, cp[8] - tol)
        self._sync_filters()

    def add_kinematic_pairs(self, b: Body) -> None:
        """Disable the pairs of body ``b`` that the kinematics says must touch or never move apart.

        * ``rigid``: links joined by fixed joints only (one rigid group) never move relative to
          each other;
        * ``adjacent``: across a movable joint, every link of the child's rigid group against every
          link of the parent's rigid group (the joint's housing overlaps its neighbours).
        """
        for la, lb, reason in adjacency.kinematic_pairs(b.tree_joints(), sorted(b.link_refs)):
            self.acm.disable(b.link_refs[la], b.link_refs[lb], reason)
        self._sync_filters()

    def rebuild_kinematic_pairs(self) -> None:
        """Recompute the ``rigid`` and ``adjacent`` pairs of every body (after a chain changed)."""
        self.acm.remove_reason(adjacency.RIGID)
        self.acm.remove_reason(adjacency.ADJACENT)
        for b in self.bodies.values():
            self.add_kinematic_pairs(b)

    def _always_colliding(self, b: Body, rng: np.random.Generator) -> None:
        n = self.options.always_collision_samples
        if n <= 0 or not b.joints:
            return
        saved = self.get_q(b)
        names = list(b.joints)
        lo = np.array([max(b.limits[k][0], -math.pi) for k in names])
        hi = np.array([min(b.limits[k][1], math.pi) for k in names])
        counts: dict[tuple[LinkRef, LinkRef], int] = {}
        for _ in range(n):
            self.set_q_array(b, names, rng.uniform(lo, hi))
            pb.performCollisionDetection(physicsClientId=self.cid)
            seen = set()
            for cp in pb.getContactPoints(bodyA=b.uid, bodyB=b.uid, physicsClientId=self.cid):
                if cp[8] < self.options.margin:
                    ra, rb = b.link_refs[cp[3]], b.link_refs[cp[4]]
                    seen.add((ra, rb) if ra <= rb else (rb, ra))
            for k in seen:
                counts[k] = counts.get(k, 0) + 1
        for (ra, rb), cnt in counts.items():
            if cnt == n:
                self.acm.disable(ra, rb, "always")
        self.set_q(b, saved)

    def _sync_filters(self) -> None:
        """Mirror the disabled pairs into Bullet's pair filter (contacts are also filtered in Python).

        Pairs disabled since the last call are filtered out in Bullet; pairs no longer disabled are
        switched back on, so Bullet never hides a contact the allowed-collision list does not allow.
        """
        c = self.cid
        where: dict[LinkRef, tuple[int, int]] = {}
        for b in self.bodies.values():
            for idx, r in b.link_refs.items():
                where[r] = (b.uid, idx)
        wanted: dict[tuple[int, int, int, int], tuple[LinkRef, LinkRef]] = {}
        for ra, rb in self.acm.disabled:
            if ra in where and rb in where:
                ua, la = where[ra]
                ub, lb = where[rb]
                wanted[(ua, ub, la, lb)] = (ra, rb)
        for key in list(self._filtered):
            if key not in wanted:
                ua, ub, la, lb = key
                if ua in self._by_uid and ub in self._by_uid:
                    pb.setCollisionFilterPair(ua, ub, la, lb, 1, physicsClientId=c)
                self._filtered.discard(key)
        for key in wanted:
            if key not in self._filtered:
                pb.setCollisionFilterPair(*key, 0, physicsClientId=c)
                self._filtered.add(key)

    def refresh(self) -> None:
        """Re-apply the allowed-collision list to Bullet after editing :attr:`acm` directly."""
        self._sync_filters()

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
        by_uid = self._by_uid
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
            out.append(Contact(ra, rb, d, cp[1], cp[3], cp[2], cp[4], cp[5], cp[6], cp[7]))
            if first:
                return out
        return out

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

    def distance(self, a: LinkRef, b: LinkRef, max_distance: float = 1.0) -> float:
        """Signed distance between two links (``max_distance`` if they are farther apart)."""
        ba, la = self.find_link(a)
        bb, lb = self.find_link(b)
        pts = pb.getClosestPoints(ba.uid, bb.uid, max_distance, la, lb, physicsClientId=self.cid)
        return min((p[8] for p in pts), default=max_distance)

    # ------------------------------------------------------------------ continuous checks
    def _levers(self, b: Body) -> dict[str, float]:
        """Per movable joint: bound on the distance from its axis of any point of the links it moves.

        The bound is config-independent: the sum of link-frame offsets along the tree below the joint
        (prismatic travel added), plus each link's geometry radius about its frame.
        """
        c = self.cid
        saved = self.get_q(b)
        self.set_q(b, {n: min(max(0.0, lo), hi) for n, (lo, hi) in b.limits.items()})
        frames = {i: self._frame(b.uid, i)[0] for i in b.link_refs}
        radius = {}
        for i in b.link_refs:
            lo, hi = pb.getAABB(b.uid, i, physicsClientId=c)
            lo, hi = np.asarray(lo), np.asarray(hi)
            if np.all(hi >= lo) and np.all(np.isfinite(lo)):
                corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                    for z in (lo[2], hi[2])])
                radius[i] = float(np.max(np.linalg.norm(corners - frames[i], axis=1)))
            else:
                radius[i] = 0.0
        children: dict[int, list[int]] = {}
        for ch, par in b.parent.items():
            children.setdefault(par, []).append(ch)
        travel = {}
        for ch in b.parent:
            t = b.child_joint_type[ch]
            if t == _PRISMATIC:  # a mimic joint's travel from its own URDF limits
                lo, hi = pb.getJointInfo(b.uid, ch, physicsClientId=c)[8:10]
                travel[ch] = max(abs(lo), abs(hi))
            else:
                travel[ch] = 0.0

        def reach(i: int) -> float:
            best = radius[i]
            for ch in children.get(i, []):
                off = float(np.linalg.norm(frames[ch] - frames[i])) + travel[ch]
                best = max(best, off + reach(ch))
            return best

        def lever(j: int) -> float:
            return 1.0 if b.child_joint_type[j] == _PRISMATIC else reach(j) + 1e-3

        levers = {n: lever(j) for n, j in b.joints.items()}
        for j, m in b.mimic.values():  # a driver also moves its followers, scaled
            levers[m.joint] += abs(m.multiplier) * lever(j)
        self.set_q(b, saved)
        return levers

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

