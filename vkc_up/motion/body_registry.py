"""A PyBullet DIRECT client and its named bodies: loading, removing, parking, finding.

:class:`BodyRegistry` is the part of a :class:`~vkc_up.motion.world.World` that owns the client: which
bodies are in the scene (:attr:`~BodyRegistry.bodies`), which are parked for reuse, and the Bullet
pair filters kept equal to the allowed-collision list (:attr:`~BodyRegistry.acm`).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Mapping, Sequence

import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.kinematics.tree import KinematicTree, Mimic
from vkc_up.motion.acm import AllowedCollisions, LinkRef
from vkc_up.motion.bodies import Body, index_body, joint_levers
from vkc_up.motion.pair_filters import FilterKey, PairFilters
from vkc_up.motion.tree_body import TreeShapes, create_tree_body, tree_rows

#: height (m) below which parked bodies wait, far from any scene and camera
_PARKING_Z = -1000.0
_ORIGIN = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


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


class BodyRegistry:
    """A PyBullet DIRECT client whose bodies have names.

    Args:
        contact_threshold: Bullet's contact-breaking threshold (m).

    Attributes:
        bodies: name -> :class:`Body` of the bodies in the scene (parked ones are not).
        by_uid: the same bodies by PyBullet id.
        acm: the allowed-collision list mirrored into Bullet's pair filter by :meth:`refresh`.
    """

    def __init__(self, contact_threshold: float) -> None:
        self.cid = pb.connect(pb.DIRECT)
        pb.setPhysicsEngineParameter(contactBreakingThreshold=contact_threshold, physicsClientId=self.cid)
        self.bodies: dict[str, Body] = {}
        self.acm = AllowedCollisions()
        self.by_uid: dict[int, Body] = {}
        self.filters = PairFilters(self.cid)
        self._parked: dict[int, set[FilterKey]] = {}  # parked body uid -> its own pair filters
        self._parkings = 0
        self.shapes = TreeShapes(self.cid)

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Disconnect the PyBullet client (the world is unusable afterwards)."""
        if self.cid is not None and pb.isConnected(self.cid):
            pb.disconnect(self.cid)
        self.cid = None

    def __enter__(self):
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
                 self_collision: bool = False, mimic: Mapping[str, Mimic] | None = None) -> Body:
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
            mimic: the file's mimic joints, when the caller has the tree it wrote (else the file is
                read for them).

        Raises:
            MotionError: name taken, or PyBullet cannot load the file.
        """
        self._free_name(name)
        flags = pb.URDF_USE_SELF_COLLISION if self_collision else 0
        try:  # PyBullet warns from C on stdout / stderr for every frame link without inertia
            with c_output_silenced():
                uid = pb.loadURDF(str(path), basePosition=list(position),
                                  baseOrientation=list(orientation), useFixedBase=fixed, flags=flags,
                                  physicsClientId=self.cid)
        except pb.error as err:
            raise MotionError(f"world: cannot load URDF {path} for body {name!r}: {err}") from None
        if mimic is None:
            from vkc_up.errors import UrdfError
            from vkc_up.kinematics.urdf_io import read_mimic

            try:
                mimic = read_mimic(path)
            except UrdfError as err:
                raise MotionError(f"world: {err}") from None
        return self._register(index_body(self.cid, name, uid, owner or name, link_owners or {},
                                         self_collision, mimic=mimic))

    def add_tree(self, name: str, tree: KinematicTree, *, position: Sequence[float] = (0, 0, 0),
                 orientation: Sequence[float] = (0, 0, 0, 1), owner: str | None = None,
                 link_owners: Mapping[str, LinkRef] | None = None, self_collision: bool = False,
                 mimic: Mapping[str, Mimic] | None = None) -> Body:
        """Make body ``name`` from a kinematic tree in memory: the body :meth:`add_urdf` loads from
        the tree's exported URDF, fixed base (see :mod:`~vkc_up.motion.tree_body`, and its
        ``unsupported`` for the trees it cannot make). Arguments as for :meth:`add_urdf`, ``mimic``
        the tree's mimic joints.

        Raises:
            MotionError: name taken, or PyBullet refuses the body.
        """
        self._free_name(name)
        try:
            uid = create_tree_body(self.cid, tree, self.shapes, position=position, orientation=orientation,
                                   self_collision=self_collision)
        except pb.error as err:
            raise MotionError(f"world: cannot make body {name!r} of model {tree.name!r}: {err}") from None
        return self._register(index_body(self.cid, name, uid, owner or name, link_owners or {},
                                         self_collision, base_name=tree.root, mimic=mimic or {},
                                         rows=tree_rows(tree)))

    def add_box(self, name: str, half_extents: Sequence[float], position: Sequence[float],
                orientation: Sequence[float] = (0, 0, 0, 1)) -> Body:
        """Add a static box obstacle (one link named ``name``, owner ``name``)."""
        self._free_name(name)
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half_extents), physicsClientId=self.cid)
        uid = pb.createMultiBody(0, col, basePosition=list(position),
                                 baseOrientation=list(orientation), physicsClientId=self.cid)
        return self._register(index_body(self.cid, name, uid, name, {}, False, base_name=name))

    def _free_name(self, name: str) -> None:
        if name in self.bodies:
            raise MotionError(f"world: a body named {name!r} is already loaded")

    def _register(self, body: Body) -> Body:
        self.bodies[body.name] = body
        self.by_uid[body.uid] = body
        body.lever = joint_levers(self.cid, body)
        self.refresh()
        return body

    def remove(self, name: str) -> None:
        """Remove body ``name`` from the world."""
        body = self.body(name)
        pb.removeBody(body.uid, physicsClientId=self.cid)
        del self.bodies[name]
        del self.by_uid[body.uid]
        self.filters.forget(body.uid)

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
        if pb.getBasePositionAndOrientation(body.uid, physicsClientId=self.cid) != _ORIGIN:
            raise MotionError(f"world: body {name!r} is not based at the origin and cannot be parked")
        self._parked[body.uid] = self.filters.release(body.uid, self.by_uid)
        del self.bodies[name]
        del self.by_uid[body.uid]
        self._parkings += 1  # each at its own place, so that parked bodies never touch
        pb.resetBasePositionAndOrientation(body.uid, (0.0, 0.0, _PARKING_Z - 10.0 * self._parkings),
                                           _ORIGIN[1], physicsClientId=self.cid)
        return body

    def unpark(self, body: Body, name: str) -> Body:
        """Put a :meth:`park`-ed body back into the scene as ``name``, at the origin; its joint
        values are those it was parked with (set them)."""
        if body.uid not in self._parked:
            raise MotionError(f"world: body {body.name!r} is not parked")
        self._free_name(name)
        own = self._parked.pop(body.uid)
        pb.resetBasePositionAndOrientation(body.uid, *_ORIGIN, physicsClientId=self.cid)
        body.name = name
        self.bodies[name] = body
        self.by_uid[body.uid] = body
        self.filters.readmit(own)
        self.refresh()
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

    def refresh(self) -> None:
        """Mirror the allowed-collision list into Bullet's pair filter (after editing :attr:`acm`
        directly, or after bodies came or went)."""
        self.filters.sync(self.bodies, self.by_uid, self.acm)
