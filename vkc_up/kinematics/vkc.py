"""The virtual kinematic chain (paper Section II, Fig. 2c): virtual base, robot, attachments, inverted objects.

Structure of the composed tree (:attr:`VirtualKinematicChain.tree`), root :data:`WORLD_LINK`::

    world -virtual_base_x (prismatic x)-> virtual_base_x_link
          -virtual_base_y (prismatic y)-> virtual_base_y_link
          -virtual_base_yaw (revolute z)-> <robot root link> -> ... arm ... -> <ee link>
          -<object>_attach_joint (fixed | revolute | prismatic, origin ee_T_at)-> <attach link>
          -> inverted object chain (Eq. 1, :mod:`~vkc_up.kinematics.inversion`) -> <object base link>
          [-<object2>_attach_joint-> <attach link 2> -> ... -> <object2 base link>]   (nested)

* The virtual joints have identity origins (the yaw joint is lifted by ``VirtualBaseOptions.z``), so
  their values are the planar pose ``(x, y, yaw)`` of the robot's root link.
* :attr:`~VirtualKinematicChain.joint_names` = the movable joints on the path world -> tip in chain
  order: ``[virtual_base_x, virtual_base_y, virtual_base_yaw, robot joints..., (attachment joint),
  object joints along the inverted path..., ...]``, then any movable joint off that path.
* The tip (:attr:`~VirtualKinematicChain.tip_link`) is the robot's EE link with nothing attached, else
  the original base link of the most recently attached object. Nested attachments hang from the tip by
  default (the cube is attached through the stick's base link).
* Object joints keep their names; their VKC values follow the inversion's sign (``q_vkc = -q_object``
  on the inverted path): use :meth:`VirtualKinematicChain.joint_map` to convert.
* Every link keeps the frame it has in the robot's / object's own URDF, so link poses in the VKC equal
  their poses in the original composition (robot on its base, object in the world) for all values.

Grasp transforms are ``attach-link -> EE`` (the pose of the EE frame in the attach link's frame, as in
the task spec), so the attachment joint's origin is ``ee_T_at = grasp^{-1}`` (the paper's
:math:`{}^{ee}_{at}T`). With ``grasp=None`` the attachment freezes the *achieved* relative pose of the
current state, as the authors' code does, so a residual pick error is frozen into the attachment
rather than snapping the object to the nominal grasp.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vkc_up.errors import KinematicsError
from vkc_up.kinematics import se3
from vkc_up.kinematics.inversion import InvertedChain, invert_chain
from vkc_up.kinematics.joint_map import JointMap, JointMapEntry, LinkMapEntry
from vkc_up.kinematics.tree import Joint, KinematicTree, frame_link

#: Root link of every VKC.
WORLD_LINK = "world"
#: The virtual base joints: prismatic x, prismatic y, revolute yaw.
VIRTUAL_BASE_JOINTS = ("virtual_base_x", "virtual_base_y", "virtual_base_yaw")
#: The virtual base's intermediate links.
VIRTUAL_BASE_LINKS = ("virtual_base_x_link", "virtual_base_y_link")
#: Owner names used in the joint map.
OWNER_BASE = "virtual_base"
OWNER_ROBOT = "robot"


def attach_joint_name(obj: str) -> str:
    """Name of the attachment joint of object ``obj``."""
    return f"{obj}_attach_joint"


@dataclass
class VirtualBaseOptions:
    """Limits of the virtual planar base (defaults: the authors' values).

    Attributes:
        x_limits, y_limits: position limits (m), default (-10, 10).
        yaw_limits: yaw limits (rad), default (-3.14, 3.14).
        velocity: velocity limits (x m/s, y m/s, yaw rad/s), default (5, 5, 5).
        effort: effort written to the URDF, default 20.
        z: height of the robot's root link above the world (m), default 0 (a root on the ground, as a
            mobile base's footprint link is; a robot file's ``base.z`` sets it, e.g. an arm's pedestal).
    """

    x_limits: tuple[float, float] = (-10.0, 10.0)
    y_limits: tuple[float, float] = (-10.0, 10.0)
    yaw_limits: tuple[float, float] = (-3.14, 3.14)
    velocity: tuple[float, float, float] = (5.0, 5.0, 5.0)
    effort: float = 20.0
    z: float = 0.0


@dataclass
class Attachment:
    """One object attached to the chain.

    Attributes:
        object: object name.
        attach_link: the object's link that became the root of its inverted chain.
        parent_link: the chain link it hangs from (the EE, or the previous object's base link).
        joint: the attachment joint (``<object>_attach_joint``; origin ``ee_T_at``).
        inverted: the inverted object chain.
    """

    object: str
    attach_link: str
    parent_link: str
    joint: Joint
    inverted: InvertedChain


@dataclass
class _ObjectRecord:
    name: str
    tree: KinematicTree
    pose: np.ndarray
    q: dict[str, float] = field(default_factory=dict)
    attachment: Attachment | None = None


def _as_pose(pose) -> np.ndarray:
    """Accept None, a 4x4, (xyz, quat_xyzw) or a flat 7-vector."""
    if pose is None:
        return np.eye(4)
    if isinstance(pose, np.ndarray) and pose.shape == (4, 4):
        return pose.astype(float).copy()
    if isinstance(pose, (tuple, list)) and len(pose) == 2:
        return se3.pose_to_matrix(pose[0], pose[1])
    arr = np.asarray(pose, dtype=float).reshape(-1)
    if arr.shape == (7,):
        return se3.pose_to_matrix(arr[:3], arr[3:])
    if arr.shape == (3,):
        return se3.translation(arr)
    raise KinematicsError(f"cannot read a pose from {pose!r} (give a 4x4, (xyz, quat_xyzw) or 7 numbers)")


def _load(model, what: str) -> KinematicTree:
    if isinstance(model, KinematicTree):
        return model.copy()
    if isinstance(model, (str, os.PathLike)):
        from vkc_up.kinematics.urdf_io import load_urdf

        return load_urdf(model)
    raise KinematicsError(f"{what}: expected a KinematicTree or a URDF path, got {type(model).__name__}")


class VirtualKinematicChain:
    """A robot on a virtual planar base, with objects attached and their chains inverted.

    Args:
        robot: the robot's tree or URDF path (its root link is moved by the virtual base).
        ee_link: the robot's end-effector link (a robot file's ``ee_link``).
        base: virtual-base limits.
        base_pose: initial ``(x, y, yaw)``.
        robot_q: initial robot joint values by name (others 0).

    Raises:
        KinematicsError: ``ee_link`` is not a robot link, or a robot name clashes with the virtual base.
    """

    def __init__(
        self,
        robot: KinematicTree | str | os.PathLike,
        ee_link: str,
        base: VirtualBaseOptions | None = None,
        base_pose: Sequence[float] = (0.0, 0.0, 0.0),
        robot_q: Mapping[str, float] | None = None,
    ):
        self.robot = _load(robot, "robot")
        self.ee_link = ee_link
        if self.ee_link not in self.robot.links:
            raise KinematicsError(
                f"end-effector link {self.ee_link!r} is not a link of robot {self.robot.name!r} ({self.robot.source})"
            )
        self.base = base or VirtualBaseOptions()
        for name in (WORLD_LINK, *VIRTUAL_BASE_LINKS):
            if name in self.robot.links:
                raise KinematicsError(f"robot {self.robot.name!r} already has a link named {name!r} (reserved for the VKC)")
        for name in VIRTUAL_BASE_JOINTS:
            if name in self.robot.joints:
                raise KinematicsError(f"robot {self.robot.name!r} already has a joint named {name!r} (reserved for the VKC)")
        self._objects: dict[str, _ObjectRecord] = {}
        self._stack: list[str] = []
        self._q: dict[str, float] = {n: 0.0 for n in (*VIRTUAL_BASE_JOINTS, *self.robot.movable_joint_names)}
        self._rebuild()
        self.set_base_pose(*base_pose)
        if robot_q:
            self.set_joint_values(robot_q)

    # ------------------------------------------------------------------ state
    def copy(self) -> "VirtualKinematicChain":
        """An independent deep copy (state, objects, attachments), e.g. to try an attach."""
        import copy as _copy

        return _copy.deepcopy(self)

    @property
    def tree(self) -> KinematicTree:
        """The composed tree (root ``world``)."""
        return self._tree

    @property
    def joint_names(self) -> list[str]:
        """Movable VKC joints: world -> tip path first (base x, y, yaw, robot, object), then the rest."""
        return list(self._joint_names)

    @property
    def tip_link(self) -> str:
        """The chain's tip: the EE, or the original base link of the last attached object."""
        if not self._stack:
            return self.ee_link
        return self._objects[self._stack[-1]].attachment.inverted.original_root

    @property
    def attached(self) -> list[str]:
        """Attached objects, first attached first."""
        return list(self._stack)

    @property
    def objects(self) -> list[str]:
        """All objects known to the chain (attached or in the world)."""
        return list(self._objects)

    @property
    def q(self) -> dict[str, float]:
        """Current VKC joint values (a copy)."""
        return {n: self._q[n] for n in self._joint_names}

    def set_joint_values(self, q: Mapping[str, float]) -> None:
        """Set VKC joint values by name (others keep their values).

        Raises:
            KinematicsError: a name is not a VKC joint.
        """
        for name, value in q.items():
            if name not in self._q:
                raise KinematicsError(f"{name!r} is not a joint of the VKC (joints: {', '.join(self._joint_names)})")
            self._q[name] = float(value)

    def set_base_pose(self, x: float, y: float, yaw: float) -> None:
        """Set the virtual base joints."""
        self.set_joint_values(dict(zip(VIRTUAL_BASE_JOINTS, (x, y, yaw))))

    def limits(self) -> dict[str, tuple[float | None, float | None, float | None]]:
        """``{vkc joint: (lower, upper, velocity)}`` in the VKC convention."""
        return {n: (self._tree.joints[n].lower, self._tree.joints[n].upper, self._tree.joints[n].velocity) for n in self._joint_names}

    # ------------------------------------------------------------------ objects
    def add_object(
        self,
        name: str,
        model: KinematicTree | str | os.PathLike,
        pose=None,
        q: Mapping[str, float] | None = None,
        prefix: str | None = None,
    ) -> KinematicTree:
        """Register an object standing in the world.

        Args:
            name: unique object name.
            model: its tree or URDF path.
            pose: world pose of its root link (4x4, ``(xyz, quat_xyzw)`` or 7 numbers; identity if None).
            q: its joint values (by its own joint names; others 0).
            prefix: prefix every link / joint name (for two copies of one URDF).

        Returns:
            The object's tree as stored (after prefixing).

        Raises:
            KinematicsError: the name is taken, or a link / joint name clashes with the robot or another object.
        """
        if name in self._objects:
            raise KinematicsError(f"object {name!r} is already in the VKC")
        tree = _load(model, f"object {name!r}")
        if prefix:
            tree = tree.renamed(prefix)
        taken_links = set(self.robot.links) | {WORLD_LINK, *VIRTUAL_BASE_LINKS}
        taken_joints = set(self.robot.joints) | set(VIRTUAL_BASE_JOINTS)
        for rec in self._objects.values():
            taken_links |= set(rec.tree.links)
            taken_joints |= set(rec.tree.joints) | {attach_joint_name(rec.name)}
        clash = sorted(set(tree.links) & taken_links)
        if clash:
            raise KinematicsError(f"object {name!r}: link names {clash} are already used in the VKC (pass prefix=...)")
        clash = sorted((set(tree.joints) | {attach_joint_name(name)}) & taken_joints)
        if clash:
            raise KinematicsError(f"object {name!r}: joint names {clash} are already used in the VKC (pass prefix=...)")
        rec = _ObjectRecord(name=name, tree=tree, pose=_as_pose(pose))
        rec.q = self._check_object_q(rec, q or {})
        self._objects[name] = rec
        return tree

    def _check_object_q(self, rec: _ObjectRecord, q: Mapping[str, float]) -> dict[str, float]:
        out = {n: 0.0 for n in rec.tree.movable_joint_names}
        for k, v in q.items():
            if k not in out:
                raise KinematicsError(f"object {rec.name!r} has no movable joint {k!r} (has {rec.tree.movable_joint_names})")
            out[k] = float(v)
        return out

    def _record(self, name: str) -> _ObjectRecord:
        rec = self._objects.get(name)
        if rec is None:
            raise KinematicsError(f"object {name!r} is not in the VKC (objects: {', '.join(self._objects) or 'none'})")
        return rec

    def set_object_state(self, name: str, pose=None, q: Mapping[str, float] | None = None) -> None:
        """Move an object that is *not* attached (pose of its root link, and/or its joint values)."""
        rec = self._record(name)
        if rec.attachment is not None:
            raise KinematicsError(f"object {name!r} is attached; move it through the VKC joints")
        if pose is not None:
            rec.pose = _as_pose(pose)
        if q is not None:
            rec.q.update(self._check_object_q(rec, {**rec.q, **q}))

    def object_tree(self, name: str) -> KinematicTree:
        """The object's own (non-inverted) tree."""
        return self._record(name).tree

    def object_pose(self, name: str) -> np.ndarray:
        """Current world pose of the object's root link (computed through the chain when attached)."""
        rec = self._record(name)
        if rec.attachment is None:
            return rec.pose.copy()
        return self.fk()[rec.tree.root]

    def object_joint_values(self, name: str) -> dict[str, float]:
        """Current joint values of the object, in its own convention."""
        rec = self._record(name)
        if rec.attachment is None:
            return dict(rec.q)
        inv = rec.attachment.inverted
        return {n: self._q[n] * inv.sign[n] for n in inv.tree.movable_joint_names}

    def attachment(self, name: str) -> Attachment | None:
        """How object ``name`` hangs on the chain (None while it is not attached)."""
        return self._record(name).attachment

    def object_link_poses(self, name: str) -> dict[str, np.ndarray]:
        """World poses of all the object's links in the current state."""
        rec = self._record(name)
        if rec.attachment is None:
            return rec.tree.fk(rec.q, rec.pose)
        P = self.fk()
        return {n: P[n] for n in rec.tree.links}

    # ------------------------------------------------------------------ attach / detach
    def attach(
        self,
        name: str,
        attach_link: str,
        grasp=None,
        *,
        joint_type: str = "fixed",
        axis: Sequence[float] = (0.0, 0.0, 1.0),
        limits: tuple[float, float] = (-np.pi, np.pi),
        velocity: float = 1.0,
        parent_link: str | None = None,
    ) -> Attachment:
        """Attach an object: invert its chain at ``attach_link`` and hang it from the tip.

        Args:
            name: the object.
            attach_link: its link to grasp (the new root of its chain).
            grasp: ``attach-link -> EE`` transform (4x4, ``(xyz, quat_xyzw)`` or 7 numbers); ``None``
                freezes the current (achieved) relative pose. A given grasp snaps the object to it.
            joint_type: attachment joint: ``fixed`` (default), ``revolute`` or ``prismatic``.
            axis, limits, velocity: of a revolute / prismatic attachment joint (axis in the attach
                link's frame); its value is 0 at the grasp transform.
            parent_link: the chain link to hang from (default: :attr:`tip_link`).

        Returns:
            The :class:`Attachment`.

        Raises:
            KinematicsError: unknown object, already attached, ``attach_link`` not in its tree,
                ``parent_link`` not in the chain, bad joint type.
        """
        rec = self._record(name)
        if rec.attachment is not None:
            raise KinematicsError(
                f"object {name!r} is already attached (at link {rec.attachment.attach_link!r}); detach it first"
            )
        if attach_link not in rec.tree.links:
            raise KinematicsError(
                f"attach link {attach_link!r} is not in the tree of object {name!r} ({rec.tree.source}); "
                f"links: {', '.join(rec.tree.link_names)}"
            )
        parent = self.tip_link if parent_link is None else parent_link
        if parent not in self._tree.links:
            raise KinematicsError(f"cannot attach {name!r} to link {parent!r}: it is not a link of the VKC")
        if joint_type not in ("fixed", "revolute", "prismatic"):
            raise KinematicsError(f"attachment joint type {joint_type!r} is not one of fixed, revolute, prismatic")
        inverted = invert_chain(rec.tree, attach_link, rec.q, rec.pose)
        P = self.fk()
        if grasp is None:
            origin = se3.inverse(P[parent]) @ inverted.root_pose
        else:
            origin = se3.inverse(_as_pose(grasp))
        j = Joint(name=attach_joint_name(name), type=joint_type, parent=parent, child=attach_link, origin=origin)
        if joint_type != "fixed":
            ax = np.asarray(axis, dtype=float)
            if not np.linalg.norm(ax) > 1e-12:
                raise KinematicsError(f"attachment of {name!r}: axis {list(axis)} is zero")
            j.axis = ax / np.linalg.norm(ax)
            j.lower, j.upper = float(limits[0]), float(limits[1])
            j.velocity, j.effort = float(velocity), 10.0
        att = Attachment(object=name, attach_link=attach_link, parent_link=parent, joint=j, inverted=inverted)
        rec.attachment = att
        self._stack.append(name)
        self._q.update(inverted.joint_values)
        if joint_type != "fixed":
            self._q[j.name] = 0.0
        try:
            self._rebuild()
        except Exception:
            self._stack.pop()
            rec.attachment = None
            for n in [*inverted.joint_values, j.name]:
                self._q.pop(n, None)
            self._rebuild()
            raise
        return att

    def detach(self, name: str) -> list[str]:
        """Detach an object, popping anything attached after it first.

        Each detached object goes back to the world with its own (non-inverted) tree: a rigid object
        as a free body at its current pose, an articulated one with its root at its current pose and
        its joint values converted back to its own convention.

        Returns:
            The detached objects, in detach order (last attached first).

        Raises:
            KinematicsError: the object is unknown or not attached.
        """
        rec = self._record(name)
        if rec.attachment is None:
            raise KinematicsError(f"object {name!r} is not attached")
        done = []
        while self._stack:
            top = self._stack[-1]
            self._detach_top()
            done.append(top)
            if top == name:
                break
        return done

    def _detach_top(self) -> None:
        name = self._stack[-1]
        rec = self._objects[name]
        P = self.fk()
        q_obj = self.object_joint_values(name)
        rec.pose = P[rec.tree.root]
        rec.q = {n: q_obj[n] for n in rec.tree.movable_joint_names}
        inv = rec.attachment.inverted
        for n in inv.tree.movable_joint_names:
            self._q.pop(n, None)
        self._q.pop(rec.attachment.joint.name, None)
        rec.attachment = None
        self._stack.pop()
        self._rebuild()

    # ------------------------------------------------------------------ composition
    def _rebuild(self) -> None:
        b = self.base
        links = [frame_link(WORLD_LINK), frame_link(VIRTUAL_BASE_LINKS[0]), frame_link(VIRTUAL_BASE_LINKS[1])]
        joints = [
            Joint(VIRTUAL_BASE_JOINTS[0], "prismatic", WORLD_LINK, VIRTUAL_BASE_LINKS[0], axis=np.array([1.0, 0, 0]),
                  lower=b.x_limits[0], upper=b.x_limits[1], velocity=b.velocity[0], effort=b.effort),
            Joint(VIRTUAL_BASE_JOINTS[1], "prismatic", VIRTUAL_BASE_LINKS[0], VIRTUAL_BASE_LINKS[1],
                  axis=np.array([0, 1.0, 0]), lower=b.y_limits[0], upper=b.y_limits[1], velocity=b.velocity[1],
                  effort=b.effort),
            Joint(VIRTUAL_BASE_JOINTS[2], "revolute", VIRTUAL_BASE_LINKS[1], self.robot.root,
                  origin=se3.translation((0.0, 0.0, b.z)), axis=np.array([0, 0, 1.0]), lower=b.yaw_limits[0],
                  upper=b.yaw_limits[1], velocity=b.velocity[2], effort=b.effort),
        ]
        links += list(self.robot.links.values())
        joints += list(self.robot.joints.values())
        frames = set()
        materials = list(self.robot.materials)
        for name in self._stack:
            att = self._objects[name].attachment
            links += list(att.inverted.tree.links.values())
            joints.append(att.joint)
            joints += list(att.inverted.tree.joints.values())
            frames |= att.inverted.tree.frame_links
            materials += att.inverted.tree.materials
        try:
            tree = KinematicTree(links, joints, name=f"{self.robot.name}_vkc", source="VKC")
        except Exception as err:  # a clash the add_object checks missed
            raise KinematicsError(f"cannot compose the VKC: {err}") from None
        tree.frame_links = frames
        tree.materials = materials
        self._tree = tree
        on_path = [j.name for j in tree.path_from_root(self.tip_link) if j.movable]
        rest = [n for n in tree.movable_joint_names if n not in set(on_path)]
        self._joint_names = on_path + rest
        for n in self._joint_names:
            self._q.setdefault(n, 0.0)

    # ------------------------------------------------------------------ kinematics
    def _full_q(self, q: Mapping[str, float] | None) -> dict[str, float]:
        out = {n: self._q[n] for n in self._joint_names}
        if q:
            for k, v in q.items():
                if k not in out:
                    raise KinematicsError(f"{k!r} is not a joint of the VKC (joints: {', '.join(self._joint_names)})")
                out[k] = float(v)
        return out

    def fk(self, q: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
        """World pose of every VKC link; ``q`` overrides the current values by name."""
        return self._tree.fk(self._full_q(q))

    def fk_batch(self, Q: np.ndarray) -> dict[str, np.ndarray]:
        """Vectorised FK; ``Q`` is ``(N, len(joint_names))`` in :attr:`joint_names` order."""
        return self._tree.fk_batch(Q, self._joint_names)

    def link_pose(self, link: str, q: Mapping[str, float] | None = None) -> np.ndarray:
        """World pose of one VKC link."""
        return self._tree.link_pose(link, self._full_q(q))

    def jacobian(self, link: str | None = None, q: Mapping[str, float] | None = None) -> np.ndarray:
        """``(6, len(joint_names))`` world-frame geometric Jacobian of ``link`` (default: the tip)."""
        return self._tree.jacobian(self.tip_link if link is None else link, self._full_q(q), self._joint_names)

    # ------------------------------------------------------------------ export
    def joint_map(self) -> JointMap:
        """The :class:`~vkc_up.kinematics.joint_map.JointMap` of the current chain."""
        joints: dict[str, JointMapEntry] = {}
        owner_of: dict[str, tuple[str, int]] = {}
        for n, src in zip(VIRTUAL_BASE_JOINTS, ("x", "y", "yaw")):
            owner_of[n] = (OWNER_BASE, 1)
        for n in self.robot.movable_joint_names:
            owner_of[n] = (OWNER_ROBOT, 1)
        links: dict[str, LinkMapEntry] = {WORLD_LINK: LinkMapEntry(OWNER_BASE, None)}
        for n in VIRTUAL_BASE_LINKS:
            links[n] = LinkMapEntry(OWNER_BASE, None)
        for n in self.robot.links:
            links[n] = LinkMapEntry(OWNER_ROBOT, n)
        for name in self._stack:
            att = self._objects[name].attachment
            for n in att.inverted.tree.movable_joint_names:
                owner_of[n] = (name, att.inverted.sign[n])
            owner_of[att.joint.name] = (f"attachment:{name}", 1)
            for n in att.inverted.tree.links:
                src = None if n in att.inverted.tree.frame_links else n
                links[n] = LinkMapEntry(name, src)
        for n in self._joint_names:
            owner, sign = owner_of[n]
            j = self._tree.joints[n]
            if owner == OWNER_BASE:
                source = ("x", "y", "yaw")[VIRTUAL_BASE_JOINTS.index(n)]
            elif owner.startswith("attachment:"):
                source = None
            else:
                source = n
            joints[n] = JointMapEntry(owner=owner, source=source, sign=sign, offset=0.0, type=j.type,
                                      lower=j.lower, upper=j.upper, velocity=j.velocity)
        mimic = {n: {"joint": m.joint, "multiplier": m.multiplier, "offset": m.offset}
                 for n in self._tree.mimic_joint_names for m in (self._tree.joints[n].mimic,)}
        return JointMap(joint_names=list(self._joint_names), joints=joints, links=links, root_link=WORLD_LINK,
                        ee_link=self.ee_link, tip_link=self.tip_link, attached=list(self._stack), mimic=mimic)

    def to_urdf(self, path: str | os.PathLike, map_path: str | os.PathLike | None = None) -> JointMap:
        """Write the VKC as one URDF (root ``world``, load with ``useFixedBase=True``) and its joint map.

        Args:
            path: the URDF file.
            map_path: the JSON joint map (default: ``path`` with suffix ``.json``).

        Returns:
            The joint map written.
        """
        from vkc_up.kinematics.urdf_io import write_urdf

        path = Path(path)
        write_urdf(self._tree, path)
        jm = self.joint_map()
        jm.save(path.with_suffix(".json") if map_path is None else map_path)
        return jm

    def __repr__(self) -> str:
        return f"VirtualKinematicChain(robot={self.robot.name!r}, tip={self.tip_link!r}, attached={self._stack}, dof={len(self._joint_names)})"
