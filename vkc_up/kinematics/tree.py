"""Kinematic trees (the paper's :math:`\\mathcal{TG}^R`, :math:`\\mathcal{TG}^O`): links, joints, FK, Jacobians.

A :class:`KinematicTree` is an immutable-by-convention set of links and joints forming one tree with a
single root. Links carry their URDF visual / collision / inertial elements as :mod:`yourdfpy`
dataclasses (``yourdfpy.Link``; mesh file names are absolute paths after :func:`load_urdf`); joints are
:class:`Joint` records with a 4x4 ``origin`` (parent link frame -> joint frame at zero), a unit ``axis``
in the joint frame and limits.

Joint semantics (URDF): ``T_world_child = T_world_parent @ origin @ M(q)`` with ``M(q)`` a rotation of
``q`` rad about ``axis`` (revolute, continuous) or a translation of ``q`` m along ``axis`` (prismatic)
and the identity for fixed joints. Joint values are passed as ``dict[joint_name, float]``; movable
joints missing from the dict are taken at 0.0, unknown names raise :class:`~vkc_up.errors.KinematicsError`.

A **mimic** joint (URDF ``<mimic joint=... multiplier=... offset=...>``) is not a degree of freedom: its
value is always ``multiplier * q[driver] + offset``, in FK, batch FK and Jacobians (its motion adds to the
driver's column), so it is not in :attr:`KinematicTree.movable_joint_names` and may not be given a value;
:attr:`KinematicTree.mimic_joint_names` lists them and :meth:`KinematicTree.mimic_values` computes them.
Its own position limits are not enforced (the driver's are): published URDFs give a mimic joint the
driver's range even when the multiplier is negative (PR2's gripper), as MoveIt also ignores them.

Jacobians are geometric, in the world frame, rows ``(v_x, v_y, v_z, w_x, w_y, w_z)`` of the link
frame's origin, columns over the given joint names (default: :attr:`KinematicTree.movable_joint_names`).
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vkc_up.errors import KinematicsError, UrdfError
from vkc_up.kinematics import se3
from vkc_up.kinematics.serial import ChainStep, SerialChain

#: Joint types a tree may contain.
SUPPORTED_JOINT_TYPES = ("fixed", "revolute", "continuous", "prismatic")
MOVABLE_JOINT_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class Mimic:
    """A mimic relation: the joint's value is ``multiplier * q[joint] + offset``."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0

    def value(self, q_driver):
        """The mimicking joint's value(s) for the driver's value(s)."""
        return self.multiplier * q_driver + self.offset


@dataclass
class Joint:
    """One joint of a kinematic tree.

    Attributes:
        name: unique joint name.
        type: ``fixed``, ``revolute``, ``continuous`` or ``prismatic``.
        parent: parent link name.
        child: child link name.
        origin: 4x4 transform from the parent link frame to the joint (= child link) frame at q = 0.
        axis: unit axis in the joint frame (ignored for fixed joints).
        lower, upper: position limits (rad or m); ``None`` when unlimited (continuous).
        velocity, effort: limits from ``<limit>``, ``None`` if absent.
        damping, friction: from ``<dynamics>``, ``None`` if absent.
        mimic: the :class:`Mimic` relation to a driving joint, ``None`` for an independent joint.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None
    damping: float | None = None
    friction: float | None = None
    mimic: Mimic | None = None

    @property
    def movable(self) -> bool:
        """True for revolute, continuous and prismatic joints."""
        return self.type in MOVABLE_JOINT_TYPES

    def motion(self, q: np.ndarray) -> np.ndarray:
        """``M(q)``: the joint's motion transform(s) for value(s) ``q`` (scalar -> 4x4, (N,) -> (N,4,4))."""
        if self.type in ("revolute", "continuous"):
            return se3.axis_angle(self.axis, q)
        if self.type == "prismatic":
            return se3.axis_translation(self.axis, q)
        q = np.asarray(q, dtype=float)
        return np.eye(4) if q.ndim == 0 else np.tile(np.eye(4), (q.shape[0], 1, 1))

    def copy(self) -> "Joint":
        """Deep copy."""
        return copy.deepcopy(self)


def placeholder_inertial():
    """A 1 g, 1e-6 kg m^2 inertial for pure frames (PyBullet assumes 1 kg when a link has none)."""
    import yourdfpy

    return yourdfpy.Inertial(origin=np.eye(4), mass=0.001, inertia=np.eye(3) * 1e-6)


def frame_link(name: str):
    """A link without geometry (a pure frame) carrying :func:`placeholder_inertial`."""
    import yourdfpy

    return yourdfpy.Link(name=name, inertial=placeholder_inertial())


def _check_joint(j: Joint, links: Mapping[str, object], source: str) -> None:
    """Validate one joint against the links; normalise its origin to a float 4x4 and its axis to unit."""
    if j.type not in SUPPORTED_JOINT_TYPES:
        raise UrdfError(
            f"{source}: joint {j.name!r} has type {j.type!r}, which is not supported "
            f"(supported: {', '.join(SUPPORTED_JOINT_TYPES)})"
        )
    for role, link_name in (("parent", j.parent), ("child", j.child)):
        if link_name not in links:
            raise UrdfError(f"{source}: joint {j.name!r} names {role} link {link_name!r}, which does not exist")
    if j.parent == j.child:
        raise UrdfError(f"{source}: joint {j.name!r} connects link {j.parent!r} to itself (a loop)")
    origin = np.asarray(j.origin, dtype=float)
    if origin.shape != (4, 4) or not np.all(np.isfinite(origin)):
        raise UrdfError(f"{source}: joint {j.name!r} has an invalid origin")
    j.origin = origin
    try:
        axis = np.asarray(j.axis if j.axis is not None else (1.0, 0.0, 0.0), dtype=float).reshape(3)
    except (ValueError, TypeError):
        raise UrdfError(f"{source}: joint {j.name!r} has an axis that is not 3 numbers: {j.axis!r}") from None
    if j.movable:
        n = float(np.linalg.norm(axis))
        if not n > 1e-12 or not np.isfinite(n):
            raise UrdfError(f"{source}: joint {j.name!r} has a zero or invalid axis {axis.tolist()}")
        axis = axis / n
    j.axis = axis
    _check_limits(j, source)


def _check_limits(j: Joint, source: str) -> None:
    for what in ("lower", "upper", "velocity", "effort"):
        value = getattr(j, what)
        if value is not None and np.isnan(value):
            raise UrdfError(f"{source}: joint {j.name!r} has a {what} limit that is not a number")
    if j.type in ("revolute", "prismatic"):
        if j.lower is None or j.upper is None:
            raise UrdfError(f"{source}: {j.type} joint {j.name!r} needs <limit lower=... upper=...>")
        if j.lower > j.upper:
            raise UrdfError(f"{source}: joint {j.name!r} has lower limit {j.lower} > upper limit {j.upper}")


def _check_mimic(j: Joint, joints: Mapping[str, Joint], source: str) -> None:
    """A mimic joint is movable and follows an independent movable joint of the tree."""
    if j.mimic is None:
        return
    if not j.movable:  # a fixed joint's mimic tag has no effect
        j.mimic = None
        return
    driver = joints.get(j.mimic.joint)
    if driver is None:
        raise UrdfError(f"{source}: joint {j.name!r} mimics joint {j.mimic.joint!r}, which does not exist")
    if not driver.movable or driver.mimic is not None or driver.name == j.name:
        what = "a fixed joint" if not driver.movable else "itself a mimic joint"
        raise UrdfError(f"{source}: joint {j.name!r} mimics joint {driver.name!r}, which is {what} "
                        "(a mimic joint follows an independent movable joint)")
    for what in ("multiplier", "offset"):
        if not np.isfinite(getattr(j.mimic, what)):
            raise UrdfError(f"{source}: joint {j.name!r} has a mimic {what} that is not a finite number")


def _single_root(links: Mapping[str, object], parent_of: Mapping[str, Joint], source: str) -> str:
    """The one link without a parent joint."""
    roots = [n for n in links if n not in parent_of]
    if len(roots) == 0:
        raise UrdfError(f"{source}: every link has a parent joint, so the joints form a loop (no root link)")
    if len(roots) > 1:
        raise UrdfError(
            f"{source}: the model has {len(roots)} root links ({', '.join(map(repr, roots))}); "
            "a kinematic tree has exactly one root (connect them with a joint)"
        )
    return roots[0]


class KinematicTree:
    """A URDF-style kinematic tree with one root.

    Args:
        links: the links (``yourdfpy.Link``), in any order; names must be unique.
        joints: the joints; exactly one link (the root) may have no parent joint.
        name: the model name (``<robot name=...>``).
        source: where the model came from (a file path or a description), used in error messages.

    Raises:
        UrdfError: duplicate names, a joint naming a missing link, an unsupported joint type, a zero
            axis, a link with two parents (loop), no root (loop) or two roots; the message names the
            source, the link and the joint.
    """

    def __init__(self, links: Iterable, joints: Iterable[Joint], name: str = "model", source: str = "<memory>"):
        self.name = name
        self.source = source
        #: links inserted by :func:`~vkc_up.kinematics.inversion.invert_chain` (pure frames)
        self.frame_links: set[str] = set()
        #: top-level ``<material>`` elements, written back on export
        self.materials: list = []
        self.links: dict[str, object] = {}
        links = list(links)
        if not links:
            raise UrdfError(f"{source}: the model has no links")
        for link in links:
            if link.name in self.links:
                raise UrdfError(f"{source}: duplicate link name {link.name!r}")
            self.links[link.name] = link
        self.joints: dict[str, Joint] = {}
        parent_of: dict[str, Joint] = {}
        for j in joints:
            if j.name in self.joints:
                raise UrdfError(f"{source}: duplicate joint name {j.name!r}")
            _check_joint(j, self.links, source)
            if j.child in parent_of:
                raise UrdfError(
                    f"{source}: link {j.child!r} has two parent joints ({parent_of[j.child].name!r} and {j.name!r}):"
                    " the graph has a loop and is not a tree"
                )
            parent_of[j.child] = j
            self.joints[j.name] = j
        self.root: str = _single_root(self.links, parent_of, source)
        self.parent_joint: dict[str, Joint] = parent_of
        self.child_joints: dict[str, list[Joint]] = {n: [] for n in self.links}
        for j in self.joints.values():
            self.child_joints[j.parent].append(j)
        self.joint_order: list[Joint] = self._breadth_first_joints()
        for j in self.joint_order:
            _check_mimic(j, self.joints, source)
        #: the independent movable joints (mimic joints follow their drivers and are not listed)
        self.movable_joint_names: list[str] = [j.name for j in self.joint_order if j.movable and j.mimic is None]
        #: the movable joints that mimic another one, in topological order
        self.mimic_joint_names: list[str] = [j.name for j in self.joint_order if j.movable and j.mimic is not None]

    def _breadth_first_joints(self) -> list[Joint]:
        """The joints in topological order (breadth first from the root); raise if a link is not reached."""
        order: list[Joint] = []
        seen = {self.root}
        frontier = [self.root]
        while frontier:
            nxt = []
            for link in frontier:
                for j in self.child_joints[link]:
                    order.append(j)
                    seen.add(j.child)
                    nxt.append(j.child)
            frontier = nxt
        if len(seen) != len(self.links):  # links not reached lie on a loop
            stuck = sorted(set(self.links) - seen)
            raise UrdfError(
                f"{self.source}: links {stuck} are not reachable from root {self.root!r}: the joints form a loop"
            )
        return order

    # ------------------------------------------------------------------ structure
    def copy(self) -> "KinematicTree":
        """Deep copy (links and joints)."""
        out = KinematicTree(
            [copy.deepcopy(link) for link in self.links.values()],
            [j.copy() for j in self.joints.values()],
            name=self.name,
            source=self.source,
        )
        out.frame_links = set(self.frame_links)
        out.materials = copy.deepcopy(self.materials)
        return out

    def renamed(self, prefix: str) -> "KinematicTree":
        """A copy with every link and joint name prefixed by ``prefix`` (e.g. two copies of one URDF)."""
        out = self.copy()
        links = []
        for link in out.links.values():
            link.name = prefix + link.name
            links.append(link)
        joints = []
        for j in out.joints.values():
            j.name, j.parent, j.child = prefix + j.name, prefix + j.parent, prefix + j.child
            if j.mimic is not None:
                j.mimic = Mimic(prefix + j.mimic.joint, j.mimic.multiplier, j.mimic.offset)
            joints.append(j)
        res = KinematicTree(links, joints, name=prefix + self.name, source=self.source)
        res.frame_links = {prefix + n for n in out.frame_links}
        res.materials = out.materials
        return res

    @property
    def link_names(self) -> list[str]:
        """All link names, root first, in topological order."""
        return [self.root] + [j.child for j in self.joint_order]

    @property
    def leaf_links(self) -> list[str]:
        """Links that are no joint's parent, in topological order (where an end-effector usually is)."""
        parents = {j.parent for j in self.joint_order}
        return [n for n in self.link_names if n not in parents]

    def require_link(self, link: str) -> None:
        """Raise KinematicsError if ``link`` is not in the tree."""
        if link not in self.links:
            raise KinematicsError(f"link {link!r} is not in model {self.name!r} ({self.source})")

    def path_from_root(self, link: str) -> list[Joint]:
        """Joints from the root down to ``link`` (root side first)."""
        self.require_link(link)
        path = []
        while link != self.root:
            j = self.parent_joint[link]
            path.append(j)
            link = j.parent
        return path[::-1]

    def subtree_links(self, link: str) -> list[str]:
        """``link`` and every link below it."""
        self.require_link(link)
        out = [link]
        i = 0
        while i < len(out):
            out.extend(j.child for j in self.child_joints[out[i]])
            i += 1
        return out

    def limits(self) -> dict[str, tuple[float | None, float | None, float | None]]:
        """``{movable joint: (lower, upper, velocity)}``."""
        return {n: (self.joints[n].lower, self.joints[n].upper, self.joints[n].velocity) for n in self.movable_joint_names}

    # ------------------------------------------------------------------ kinematics
    def _values(self, q: Mapping[str, float] | None) -> dict[str, float]:
        q = dict(q or {})
        for name in q:
            j = self.joints.get(name)
            if j is None or not j.movable:
                raise KinematicsError(f"{name!r} is not a movable joint of model {self.name!r} ({self.source})")
            if j.mimic is not None:
                raise KinematicsError(f"{name!r} mimics {j.mimic.joint!r} in model {self.name!r} ({self.source}): "
                                      "set the driving joint")
        return q

    def _value(self, j: Joint, q: Mapping[str, float]) -> float:
        """The value of movable joint ``j`` under ``q`` (a mimic joint's from its driver)."""
        if j.mimic is not None:
            return float(j.mimic.value(float(q.get(j.mimic.joint, 0.0))))
        return float(q.get(j.name, 0.0))

    def mimic_values(self, q: Mapping[str, float] | None = None) -> dict[str, float]:
        """``{mimic joint: value}`` for the independent joint values ``q`` (missing drivers at 0)."""
        q = dict(q or {})
        return {n: self._value(self.joints[n], q) for n in self.mimic_joint_names}

    def fk(self, q: Mapping[str, float] | None = None, base: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Forward kinematics: world pose of every link.

        Args:
            q: joint values by name; movable joints not given are at 0.
            base: world pose (4x4) of the root link; identity if ``None``.

        Returns:
            ``{link name: 4x4 world pose}``.
        """
        q = self._values(q)
        poses = {self.root: np.eye(4) if base is None else np.asarray(base, dtype=float).copy()}
        for j in self.joint_order:
            T = poses[j.parent] @ j.origin
            if j.movable:
                T = T @ j.motion(self._value(j, q))
            poses[j.child] = T
        return poses

    def fk_batch(
        self, Q: np.ndarray, joint_names: Sequence[str] | None = None, base: np.ndarray | None = None
    ) -> dict[str, np.ndarray]:
        """Vectorised FK for ``N`` joint vectors.

        Args:
            Q: ``(N, len(joint_names))`` joint values.
            joint_names: the columns of ``Q`` (default :attr:`movable_joint_names`); others are at 0.
            base: 4x4 or ``(N, 4, 4)`` root poses.

        Returns:
            ``{link: (N, 4, 4)}``.
        """
        names = list(self.movable_joint_names if joint_names is None else joint_names)
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if Q.shape[1] != len(names):
            raise KinematicsError(f"fk_batch: Q has {Q.shape[1]} columns for {len(names)} joint names")
        self._values({n: 0.0 for n in names})
        col = {n: i for i, n in enumerate(names)}
        N = Q.shape[0]
        B = np.eye(4) if base is None else np.asarray(base, dtype=float)
        poses = {self.root: np.broadcast_to(B, (N, 4, 4)).copy()}
        for j in self.joint_order:
            T = poses[j.parent] @ j.origin
            source = j.name if j.mimic is None else j.mimic.joint
            if j.movable and source in col:
                values = Q[:, col[source]]
                T = T @ j.motion(values if j.mimic is None else j.mimic.value(values))
            poses[j.child] = T
        return poses

    def link_pose(self, link: str, q: Mapping[str, float] | None = None, base: np.ndarray | None = None) -> np.ndarray:
        """World pose (4x4) of one link."""
        self.require_link(link)
        q = self._values(q)
        T = np.eye(4) if base is None else np.asarray(base, dtype=float).copy()
        for j in self.path_from_root(link):
            T = T @ j.origin
            if j.movable:
                T = T @ j.motion(self._value(j, q))
        return T

    def jacobian(
        self,
        link: str,
        q: Mapping[str, float] | None = None,
        joint_names: Sequence[str] | None = None,
        base: np.ndarray | None = None,
    ) -> np.ndarray:
        """Geometric Jacobian of ``link``'s frame origin in the world frame.

        Args:
            link: the link.
            q: joint values by name (missing -> 0).
            joint_names: the columns (default :attr:`movable_joint_names`); joints not on the path from
                the root to ``link`` give zero columns.
            base: world pose of the root.

        Returns:
            ``(6, len(joint_names))``: rows ``v_x, v_y, v_z, w_x, w_y, w_z``.
        """
        self.require_link(link)
        names = list(self.movable_joint_names if joint_names is None else joint_names)
        q = self._values(q)
        self._values({n: 0.0 for n in names})
        col = {n: i for i, n in enumerate(names)}
        J = np.zeros((6, len(names)))
        T = np.eye(4) if base is None else np.asarray(base, dtype=float).copy()
        frames = []
        for j in self.path_from_root(link):
            Tj = T @ j.origin
            if j.movable:
                frames.append((j, Tj))
                T = Tj @ j.motion(self._value(j, q))
            else:
                T = Tj
        # a mimic joint's motion is its driver's, scaled by the multiplier
        frames = [(j, Tj, j.name if j.mimic is None else j.mimic.joint) for j, Tj in frames]
        frames = [(j, Tj, src) for j, Tj, src in frames if src in col]
        if frames:
            cols = se3.jacobian_columns(
                [Tj[:3, :3] @ j.axis for j, Tj, _ in frames], [Tj[:3, 3] for _, Tj, _ in frames],
                [j.type == "prismatic" for j, _, _ in frames], T[:3, 3])
            for i, (j, _, src) in enumerate(frames):
                J[:, col[src]] += cols[:, i] * (1.0 if j.mimic is None else j.mimic.multiplier)
        return J

    def serial_chain(self, link: str, joint_names: Sequence[str] | None = None,
                     q: Mapping[str, float] | None = None) -> SerialChain:
        """The :class:`~vkc_up.kinematics.serial.SerialChain` of ``link`` over ``joint_names`` (its
        columns, default :attr:`movable_joint_names`): its pose and Jacobian equal :meth:`link_pose`
        and :meth:`jacobian`; the other movable joints on the path are held at their values in ``q``
        (missing: 0); the root's pose is the chain's ``base`` argument."""
        self.require_link(link)
        names = list(self.movable_joint_names if joint_names is None else joint_names)
        self._values({n: 0.0 for n in names})
        q = self._values(q)
        col = {n: i for i, n in enumerate(names)}
        steps = []
        for j in self.path_from_root(link):
            if not j.movable:
                steps.append(ChainStep(j.origin))
                continue
            kind = "prismatic" if j.type == "prismatic" else "revolute"
            src = j.name if j.mimic is None else j.mimic.joint
            m, off = (1.0, 0.0) if j.mimic is None else (j.mimic.multiplier, j.mimic.offset)
            if src in col:
                steps.append(ChainStep(j.origin, kind, tuple(j.axis), col[src], m, off))
            else:
                steps.append(ChainStep(j.origin, kind, tuple(j.axis), None, 1.0, self._value(j, q)))
        return SerialChain(steps, len(names))

    def __repr__(self) -> str:
        return (
            f"KinematicTree({self.name!r}, root={self.root!r}, {len(self.links)} links, "
            f"{len(self.joints)} joints, movable={self.movable_joint_names})"
        )
