"""Kinematic model of a VKC body in a :class:`vkc_up.motion.world.World`, for trajopt.

Forward kinematics (``getLinkState``) and geometric world-frame Jacobians (joint origins from the
same link frames, axes as :mod:`vkc_up.motion.body_chain` reads them, mimic followers included) come from the body the world holds, so the collision geometry, the link frames and the
Jacobians all describe the same model. Joints of the body that are not planned (for the non-VKC
baseline: the base joints while the arm moves) stay at the values given as ``fixed``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import pybullet as pb

from vkc_up.errors import MotionError
from vkc_up.kinematics.se3 import jacobian_columns, quat_to_matrix, rotate_by_quats
from vkc_up.motion.body_chain import joint_terms

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.world import Body, World

__all__ = ["BulletModel"]


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class BulletModel:
    """Implements :class:`~vkc_up.motion.trajopt.goals.KinematicModel` on a PyBullet body.

    Args:
        world: the world holding the body.
        body: body name or :class:`~vkc_up.motion.world.Body` (the VKC).
        joint_names: planned joints, in trajectory-column order (each a movable joint of the body).
        fixed: values of the body's other movable joints (default: their current values).

    Raises:
        MotionError: a joint name is not a movable joint of the body.
    """

    def __init__(self, world: "World", body: "str | Body", joint_names: Sequence[str],
                 fixed: Mapping[str, float] | None = None) -> None:
        self.world = world
        self.body = world.body(body) if isinstance(body, str) else body
        self.joint_names = tuple(joint_names)
        b = self.body
        for n in self.joint_names:
            if n not in b.joints:
                raise MotionError(f"trajopt: body {b.name!r} has no movable joint {n!r} "
                                  f"(movable: {list(b.joints)})")
        current = world.get_q(b)
        others = {n: v for n, v in current.items() if n not in self.joint_names}
        for n, v in (fixed or {}).items():
            if n not in b.joints:
                raise MotionError(f"trajopt: body {b.name!r} has no movable joint {n!r} to hold fixed")
            if n not in self.joint_names:
                others[n] = float(v)
        self.fixed = others
        self.uid = b.uid
        self.cid = world.cid
        self.lower = np.array([b.limits[n][0] for n in self.joint_names])
        self.upper = np.array([b.limits[n][1] for n in self.joint_names])
        self._q: np.ndarray | None = None
        # the planned joints and their mimic followers, axes in the child links' URDF frames
        terms = joint_terms(world, b, self.joint_names)
        self._jidx = [t.index for t in terms]
        self._cols = np.array([t.column for t in terms], int)
        self._mult = np.array([t.multiplier for t in terms], float)
        self._axes = np.array([t.axis for t in terms], float).reshape(-1, 3)
        self._prismatic = np.array([t.prismatic for t in terms], bool)
        self._summed = len(set(self._cols.tolist())) < len(terms)  # a follower shares its driver's column
        self._anc: dict[int, np.ndarray] = {}
        self._frames = None
        world.set_q(b, others)

    # -- state ---------------------------------------------------------------------------------
    def set(self, q: np.ndarray) -> None:
        """Put the body at planned state ``q`` (no-op if it is already there)."""
        q = np.asarray(q, dtype=float)
        if self._q is not None and np.array_equal(q, self._q):
            return
        self.world.meter.tick()  # one state evaluated: the optimiser's budgets count these
        self.world.set_q_array(self.body, self.joint_names, q)
        self._q = q.copy()
        self._frames = None

    def invalidate(self) -> None:
        """Forget the cached state (call after someone else moved the body)."""
        self._q = None
        self._frames = None

    def link_index(self, link: str) -> int:
        try:
            return self.body.link_index[link]
        except KeyError:
            raise MotionError(f"trajopt: body {self.body.name!r} has no link {link!r}") from None

    # -- kinematics ------------------------------------------------------------------------------
    def link_pose(self, link: str, q: np.ndarray) -> np.ndarray:
        self.set(q)
        return self.frame(self.link_index(link))

    def frame(self, idx: int) -> np.ndarray:
        """World 4x4 of link index ``idx``'s URDF frame at the current state."""
        pos, orn = self.world.link_pose(self.body, idx)
        T = np.eye(4)
        T[:3, :3] = quat_to_matrix(orn)
        T[:3, 3] = pos
        return T

    def link_jacobian(self, link: str, q: np.ndarray) -> np.ndarray:
        self.set(q)
        idx = self.link_index(link)
        return self.point_jacobian(idx, self.frame(idx)[:3, 3])

    def _joint_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """World origins (k, 3) and world axes (k, 3) of the joints the planned ones drive (each
        joint's frame is its child link's URDF frame), cached per state."""
        if self._frames is None:
            states = pb.getLinkStates(self.uid, self._jidx, computeForwardKinematics=True,
                                      physicsClientId=self.cid)
            origins = np.array([st[4] for st in states], float).reshape(-1, 3)
            quats = np.array([st[5] for st in states], float).reshape(-1, 4)
            self._frames = (origins, rotate_by_quats(quats, self._axes))
        return self._frames

    def _ancestors(self, idx: int) -> np.ndarray:
        """Mask of the driven joints (see :meth:`_joint_frames`) that move link ``idx``."""
        m = self._anc.get(idx)
        if m is None:
            chain, i = set(), idx
            while i >= 0:
                chain.add(i)
                i = self.body.parent[i]
            m = self._anc[idx] = np.array([j in chain for j in self._jidx])
        return m

    def link_origin_jacobian(self, idx: int) -> tuple[np.ndarray, np.ndarray]:
        """(origin of link ``idx``'s URDF frame, its (6, n) world Jacobian) at the current state.

        Geometric: column j is ``[a_j × (o - o_j); a_j]`` (revolute) or ``[a_j; 0]`` (prismatic) with
        the joint axis a_j and origin o_j in the world (the URDF joint frame is the child link's
        frame), plus each mimic follower's column times its multiplier; the axes come from
        :func:`~vkc_up.motion.body_chain.joint_terms`. PyBullet's ``calculateJacobian`` is not used: it builds an inverse-dynamics tree that
        rejects the exported VKC's inertia tensors when they are asymmetric by 1e-15.
        """
        n = len(self.joint_names)
        if idx < 0:
            return np.zeros(3), np.zeros((6, n))
        st = pb.getLinkState(self.uid, idx, computeForwardKinematics=True, physicsClientId=self.cid)
        o = np.asarray(st[4])
        J = np.zeros((6, n))
        origins, axes = self._joint_frames()
        cols = np.flatnonzero(self._ancestors(idx))
        if cols.size:
            jc = jacobian_columns(axes[cols], origins[cols], self._prismatic[cols], o)
            if self._summed:
                np.add.at(J, (slice(None), self._cols[cols]), jc * self._mult[cols])
            else:
                J[:, self._cols[cols]] = jc
        return o, J

    def point_jacobian(self, idx: int, point: np.ndarray) -> np.ndarray:
        """(6, n) Jacobian [v of world point ``point`` fixed to link ``idx``; ω] at the current state."""
        o, J = self.link_origin_jacobian(idx)
        out = J.copy()
        out[:3] = J[:3] - _skew(np.asarray(point) - o) @ J[3:]
        return out
