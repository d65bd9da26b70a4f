"""The data of a robot description (see :mod:`vkc_up.robots.description` for the file format)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.kinematics.tree import KinematicTree
from vkc_up.robots.schema import DEFAULT_LIMITS
from vkc_up.robots.srdf import Srdf


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class ToolFrame:
    """The TCP relative to the EE link and the hand's approach / closing axes (in the TCP frame).

    Attributes:
        tcp: 4x4 pose of the TCP in the EE link frame.
        approach: unit vector, the direction the hand moves in to grasp.
        closing: unit vector perpendicular to ``approach``, the direction the fingers close along.
    """

    tcp: np.ndarray = field(default_factory=lambda: np.eye(4))
    approach: tuple[float, float, float] = (1.0, 0.0, 0.0)
    closing: tuple[float, float, float] = (0.0, 1.0, 0.0)

    def canonical_to_tcp(self) -> np.ndarray:
        """4x4 rotation taking the canonical tool frame (x approach, y closing) to the TCP frame."""
        a = np.asarray(self.approach, dtype=float)
        c = np.asarray(self.closing, dtype=float)
        T = np.eye(4)
        T[:3, :3] = np.stack([a, c, np.cross(a, c)], axis=0)
        return T

    def ee_grasp(self, attach_T_tool: np.ndarray) -> np.ndarray:
        """The attach-link -> EE grasp for a grasp given as the canonical tool frame in the attach link."""
        return np.asarray(attach_T_tool, dtype=float) @ self.canonical_to_tcp() @ se3.inverse(self.tcp)

    def tool_pose(self, attach_T_ee: np.ndarray) -> np.ndarray:
        """The canonical tool frame in the attach link for an attach-link -> EE grasp of this hand
        (the inverse of :meth:`ee_grasp`): ``other.ee_grasp(self.tool_pose(g))`` carries a grasp over."""
        return np.asarray(attach_T_ee, dtype=float) @ self.tcp @ se3.inverse(self.canonical_to_tcp())


@dataclass(frozen=True)
class BaseSpec:
    """The virtual planar base: the root link it moves, its height, and the joints it stands for."""

    link: str
    z: float = 0.0
    replaces: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class Shape:
    """A primitive collision shape: ``kind`` box (size x y z), cylinder (radius, length) or sphere (radius).

    ``visual`` shapes are drawn too: a part the robot file adds (a pedestal), not just a simpler
    outline of geometry the URDF already draws (a footprint box).
    """

    kind: str
    size: tuple[float, ...]
    origin: np.ndarray
    visual: bool = False


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class CollisionOverride:
    """New collision shapes of one link; ``replace`` drops the URDF's own, else they are added."""

    shapes: tuple[Shape, ...]
    replace: bool = True


@dataclass(frozen=True)
class Hand:
    """The gripper (:mod:`vkc_up.robots.hand`): its joints, their open and closed values, the links
    that may touch a grasped object, and the opening width (m)."""

    joints: tuple[str, ...]
    open: Mapping[str, float]
    closed: Mapping[str, float]
    contact_links: tuple[str, ...]
    width: float


@dataclass(frozen=True)
class RateLimits:
    """Velocity / acceleration / jerk bounds of one joint (None: take the URDF's or the defaults)."""

    velocity: float | None = None
    acceleration: float | None = None
    jerk: float | None = None


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class RobotDescription:
    """One robot as data, checked against its URDF (and SRDF).

    Frozen like every options object: derive a variant with :func:`dataclasses.replace`; the tree and
    the mappings are shared, never mutated (:meth:`planning_tree` builds its tree from a copy, once per
    description, and shares that too: a variant made by ``replace`` builds its own).

    Attributes:
        name: robot name.
        source: the robot file.
        urdf: the URDF file (None for a built-in generated model).
        tree: the URDF's tree with the collision overrides applied (all joints as in the URDF).
        srdf: the parsed SRDF, if any.
        group: the planning group's movable joints, base to tip.
        ee_link: the end-effector link (grasps are attach-link -> EE transforms).
        tool: the tool frame.
        base: the virtual planar base.
        home: the home posture (every group joint).
        held: the values of the movable joints outside the group (fixed in :meth:`planning_tree`,
            but for the hand's joints, which close and open during a grasp: their start values).
        configurations: named group configurations (``goto-vkc`` targets), SRDF states included.
        collision: collision overrides by link.
        limits: rate limits by joint (``default`` for every group joint without its own).
        disabled_collisions: ``(link1, link2, reason)`` from the SRDF.
        layout: the file's task-layout values (``table_height``, ``standoff``, ``seed_radius``;
            :mod:`vkc_up.robots.layout` derives those not given).
        hand: the gripper, if the file describes one.
        warnings: what was skipped while reading (SRDF elements and unused groups), one line each.
    """

    name: str
    source: str
    urdf: Path | None
    tree: KinematicTree
    srdf: Srdf | None
    group: tuple[str, ...]
    ee_link: str
    tool: ToolFrame
    base: BaseSpec
    home: Mapping[str, float]
    held: Mapping[str, float]
    configurations: Mapping[str, Mapping[str, float]]
    collision: Mapping[str, CollisionOverride]
    limits: Mapping[str, RateLimits]
    disabled_collisions: tuple[tuple[str, str, str], ...] = ()
    layout: Mapping[str, float] = field(default_factory=dict)
    hand: Hand | None = None
    warnings: tuple[str, ...] = ()

    @property
    def dof(self) -> int:
        """Degrees of freedom of the robot on its virtual base (3 + the group)."""
        return 3 + len(self.group)

    def planning_tree(self) -> KinematicTree:
        """The tree with every movable joint outside the group and the hand fixed at its held value (a mimic joint
        of a held driver at the value the driver gives it; mimic joints of group joints stay and
        follow them), and the rate limits' velocities written into the group joints.

        Built once per description and shared by every caller: read it, never change it (a
        :class:`~vkc_up.kinematics.vkc.VirtualKinematicChain` built on it works on its own copy)."""
        return self._planning_tree

    @cached_property
    def _planning_tree(self) -> KinematicTree:
        # cached_property writes the instance's __dict__ directly, which a frozen dataclass allows
        tree = self.tree.copy()
        fixed = {n: v for n, v in self.held.items() if n not in self.hand_joints}  # the fingers move
        held = {**fixed, **{n: v for n, v in tree.mimic_values(fixed).items()
                            if tree.joints[n].mimic.joint in fixed}}
        for name, value in held.items():  # mimic joints of a held driver are held with it
            j = tree.joints[name]
            j.origin = j.origin @ j.motion(value)
            j.type, j.lower, j.upper, j.mimic = "fixed", None, None, None
        for name in self.group:
            lim = self.limits.get(name) or self.limits.get(DEFAULT_LIMITS)
            if lim is not None and lim.velocity is not None:
                tree.joints[name].velocity = lim.velocity
        return KinematicTree(tree.links.values(), tree.joint_order, name=tree.name, source=tree.source)

    def base_options(self):
        """The :class:`~vkc_up.kinematics.vkc.VirtualBaseOptions` of this robot's virtual planar base."""
        from vkc_up.kinematics.vkc import VirtualBaseOptions

        return VirtualBaseOptions(z=self.base.z)

    def vkc(self, base_pose=(0.0, 0.0, 0.0), q: Mapping[str, float] | None = None):
        """A :class:`~vkc_up.kinematics.vkc.VirtualKinematicChain` of the robot at ``home`` (updated by ``q``)."""
        from vkc_up.kinematics.vkc import VirtualKinematicChain

        fingers = {n: self.held[n] for n in self.hand_joints}
        return VirtualKinematicChain(self.planning_tree(), ee_link=self.ee_link, base=self.base_options(),
                                     base_pose=base_pose, robot_q={**fingers, **self.home, **dict(q or {})})

    @property
    def hand_joints(self) -> tuple[str, ...]:
        """The gripper joints (movable in the chain, outside the group; none without a hand)."""
        return self.hand.joints if self.hand is not None else ()

    def rate_limits(self, joint: str) -> RateLimits:
        """The rate limits of a group joint: its own entry, else ``default``, else empty."""
        return self.limits.get(joint) or self.limits.get(DEFAULT_LIMITS) or RateLimits()


