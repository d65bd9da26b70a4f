"""Forward kinematics and the geometric Jacobian of one link, compiled for repeated evaluation.

A :class:`SerialChain` is the path from a tree's root to one link, reduced to what an iterative IK
evaluates thousands of times: the constant transforms between its movable joints (fixed joints, and
movable joints that are not solved for, folded in at their given values) and, per movable joint, the
column of the joint vector that drives it (with a mimic joint's multiplier and offset). Each joint axis
is turned onto the joint frame's z axis when the chain is built, so a joint's motion is ``Rz(q)`` or
``Tz(q)``, and the chain is evaluated on Python floats:

    T_link = T_base  A_1 M_1(q_1)  A_2 M_2(q_2) ... A_n M_n(q_n)  A_tail,

with URDF semantics (``T_child = T_parent @ origin @ M(q)``, :mod:`vkc_up.kinematics.tree`). The
Jacobian is geometric, in the world frame, rows ``(v; w)`` of the link frame's origin (the same as
:meth:`~vkc_up.kinematics.tree.KinematicTree.jacobian`); a mimic joint's motion adds to its driver's
column, scaled by the multiplier.

A chain is built from a :class:`~vkc_up.kinematics.tree.KinematicTree`
(:meth:`~vkc_up.kinematics.tree.KinematicTree.serial_chain`) or from any description of the path as
:class:`ChainStep` records (the motion side builds one from the frames a PyBullet body was loaded with).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vkc_up.errors import KinematicsError
from vkc_up.kinematics import se3


@dataclass(frozen=True)
class ChainStep:
    """One joint on the path, root side first.

    Attributes:
        origin: 4x4 transform from the previous link frame to this joint's frame at zero.
        kind: ``"revolute"``, ``"prismatic"`` or ``"fixed"``.
        axis: unit axis in the joint frame (ignored for ``"fixed"``).
        column: index of the driving value in the joint vector; None = held at ``offset``.
        multiplier: the joint's value is ``multiplier * q[column] + offset``.
        offset: see ``multiplier``; the joint's value when ``column`` is None.
    """

    origin: np.ndarray
    kind: str = "fixed"
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    column: int | None = None
    multiplier: float = 1.0
    offset: float = 0.0


def _z_onto(axis: np.ndarray) -> np.ndarray:
    """A rotation taking the z axis onto the unit vector ``axis``."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, a)
    s, c = float(np.linalg.norm(v)), float(a[2])
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    return se3.axis_angle(v / s, float(np.arctan2(s, c)))[:3, :3]


class SerialChain:
    """FK and Jacobian of one link over ``n_columns`` joint values (see the module docstring).

    Args:
        steps: the joints from the root to the link, root side first.
        n_columns: length of the joint vector the chain is evaluated at.
        tail: transform from the last step's frame to the link frame (default identity).

    Raises:
        KinematicsError: a step of an unknown kind or with a column outside the joint vector.
    """

    def __init__(self, steps: Sequence[ChainStep], n_columns: int, tail: np.ndarray | None = None) -> None:
        self.n_columns = int(n_columns)
        const = np.eye(4)
        blocks, columns, mult, offs, prismatic = [], [], [], [], []
        for st in steps:
            if st.kind not in ("revolute", "prismatic", "fixed"):
                raise KinematicsError(f"serial chain: unknown joint kind {st.kind!r}")
            const = const @ np.asarray(st.origin, float)
            if st.kind == "fixed" or st.column is None:
                if st.kind != "fixed":  # held at its value: a constant motion
                    const = const @ _motion(st.kind, np.asarray(st.axis, float), st.offset)
                continue
            if not 0 <= st.column < self.n_columns:
                raise KinematicsError(f"serial chain: column {st.column} outside a joint vector of {n_columns}")
            # the axis turned onto z: A R_a Mz(q) R_a^T, the R_a^T carried into the next constant
            r = np.eye(4)
            r[:3, :3] = _z_onto(st.axis)
            blocks.append(const @ r)
            const = r.T
            columns.append(st.column)
            mult.append(st.multiplier)
            offs.append(st.offset)
            prismatic.append(st.kind == "prismatic")
        tail = const @ (np.eye(4) if tail is None else np.asarray(tail, float))
        # 3x4 row-major tuples of Python floats: for these few joints numpy's per-call overhead
        # costs more than the arithmetic (an IK evaluates the chain at every iteration)
        self._blocks = [_rows(b) for b in blocks]
        self._tail = _rows(tail)
        self._joints = list(zip(self._blocks, columns, mult, offs, prismatic))

    def _frames(self, q: Sequence[float], base: np.ndarray | None) -> tuple[list[tuple], tuple]:
        """The world frames (3x4 tuples) after each movable joint's motion, and the link's pose."""
        qv = np.asarray(q, float).tolist()
        t = _IDENTITY if base is None else _rows(np.asarray(base, float))
        frames = []
        for block, c, m, o, prismatic in self._joints:
            t0, t1, t2, t3, t4, t5, t6, t7, t8, t9, t10, t11 = _compose(t, block)
            v = m * qv[c] + o
            if prismatic:  # Tz(v)
                t = (t0, t1, t2, t3 + v * t2, t4, t5, t6, t7 + v * t6, t8, t9, t10, t11 + v * t10)
            else:  # Rz(v)
                cs, sn = math.cos(v), math.sin(v)
                t = (t0 * cs + t1 * sn, t1 * cs - t0 * sn, t2, t3, t4 * cs + t5 * sn, t5 * cs - t4 * sn, t6, t7,
                     t8 * cs + t9 * sn, t9 * cs - t8 * sn, t10, t11)
            frames.append(t)
        return frames, _compose(t, self._tail)

    def pose(self, q: Sequence[float], base: np.ndarray | None = None) -> np.ndarray:
        """World pose (4x4) of the link at joint vector ``q``; ``base`` is the root's world pose."""
        return _matrix(self._frames(q, base)[1])

    def pose_and_jacobian(self, q: Sequence[float], base: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(world pose 4x4, geometric Jacobian 6 x ``n_columns``) of the link at ``q``."""
        frames, tip = self._frames(q, base)
        px, py, pz = tip[3], tip[7], tip[11]
        jac = [[0.0] * self.n_columns for _ in range(6)]
        for f, (_, c, m, _, prismatic) in zip(frames, self._joints):
            ax, ay, az = f[2], f[6], f[10]  # the joint's world axis: its frame's z
            if prismatic:
                col = (ax, ay, az, 0.0, 0.0, 0.0)
            else:
                rx, ry, rz = px - f[3], py - f[7], pz - f[11]
                col = (ay * rz - az * ry, az * rx - ax * rz, ax * ry - ay * rx, ax, ay, az)
            for r in range(6):
                jac[r][c] += m * col[r]
        return _matrix(tip), np.array(jac)


_IDENTITY = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)


def _rows(t: np.ndarray) -> tuple:
    """The top 3x4 of a 4x4 transform as a row-major tuple of floats."""
    return tuple(t[:3, :4].reshape(-1).tolist())


def _matrix(t: tuple) -> np.ndarray:
    return np.array([t[0:4], t[4:8], t[8:12], (0.0, 0.0, 0.0, 1.0)])


def _compose(t: tuple, a: tuple) -> tuple:
    """``t @ a`` of two 3x4 row-major rigid transforms."""
    t0, t1, t2, t3, t4, t5, t6, t7, t8, t9, t10, t11 = t
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = a
    return (t0 * a0 + t1 * a4 + t2 * a8, t0 * a1 + t1 * a5 + t2 * a9, t0 * a2 + t1 * a6 + t2 * a10,
            t0 * a3 + t1 * a7 + t2 * a11 + t3,
            t4 * a0 + t5 * a4 + t6 * a8, t4 * a1 + t5 * a5 + t6 * a9, t4 * a2 + t5 * a6 + t6 * a10,
            t4 * a3 + t5 * a7 + t6 * a11 + t7,
            t8 * a0 + t9 * a4 + t10 * a8, t8 * a1 + t9 * a5 + t10 * a9, t8 * a2 + t9 * a6 + t10 * a10,
            t8 * a3 + t9 * a7 + t10 * a11 + t11)


def _motion(kind: str, axis: np.ndarray, value: float) -> np.ndarray:
    return se3.axis_translation(axis, value) if kind == "prismatic" else se3.axis_angle(axis, value)
