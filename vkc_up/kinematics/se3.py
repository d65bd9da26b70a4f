"""Homogeneous transforms (SE(3)) in numpy.

Conventions: 4x4 matrices ``T`` mapping child-frame coordinates to parent-frame coordinates
(``p_parent = T @ p_child``); quaternions are ``(x, y, z, w)`` as PyBullet uses them; roll-pitch-yaw is
the URDF convention (fixed axes x, y, z: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``). Every function also
accepts stacks of transforms / angles (leading batch dimensions) where noted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def identity() -> np.ndarray:
    """Return a fresh 4x4 identity transform."""
    return np.eye(4)


def inverse(T: np.ndarray) -> np.ndarray:
    """Invert rigid transforms (Eq. 1 of the paper): ``[[R^T, -R^T p], [0, 1]]``.

    Args:
        T: ``(..., 4, 4)`` rigid transforms.

    Returns:
        The inverses, same shape.
    """
    T = np.asarray(T, dtype=float)
    out = np.zeros_like(T)
    R = T[..., :3, :3]
    p = T[..., :3, 3]
    Rt = np.swapaxes(R, -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, p)
    out[..., 3, 3] = 1.0
    return out


def translation(xyz: Sequence[float]) -> np.ndarray:
    """Pure translation transform."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def _quat_rows(quat_xyzw) -> list[list[float]]:
    """The rows of :func:`quat_to_matrix` as Python floats."""
    x, y, z, w = map(float, quat_xyzw)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 1e-12:
        raise ValueError(f"quaternion {tuple(quat_xyzw)} has zero norm")
    x, y, z, w = x / n, y / n, z / n, w / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def quat_to_matrix(quat_xyzw: Sequence[float]) -> np.ndarray:
    """3x3 rotation matrix of a quaternion ``(x, y, z, w)`` (normalised first).

    Raises:
        ValueError: for a zero quaternion.
    """
    # scalar floats, not numpy: this runs for every link frame of every IK iteration
    return np.array(_quat_rows(quat_xyzw))


def quats_to_matrices(quats_xyzw) -> np.ndarray:
    """``(k, 3, 3)`` rotation matrices of ``k`` quaternions ``(x, y, z, w)``, each equal to
    :func:`quat_to_matrix`'s bit for bit (the same scalar operations; one array built at the end).

    Raises:
        ValueError: for a zero quaternion.
    """
    return np.array([_quat_rows(q) for q in quats_xyzw], dtype=float).reshape(-1, 3, 3)


def rotate_by_quats(quats_xyzw: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Each row of ``vectors`` (k, 3) rotated by the unit quaternion ``(x, y, z, w)`` in the same
    row of ``quats_xyzw`` (k, 4): ``v + 2w (u × v) + 2 u × (u × v)`` with u the vector part."""
    Q = np.asarray(quats_xyzw, dtype=float).reshape(-1, 4)
    v = np.asarray(vectors, dtype=float).reshape(-1, 3)
    u, w = Q[:, :3], Q[:, 3:4]

    def cross(a, b):
        return np.column_stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                                a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                                a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]])

    t = 2.0 * cross(u, v)
    return v + w * t + cross(u, t)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Quaternion ``(x, y, z, w)`` with ``w >= 0`` of a 3x3 rotation matrix (or the top-left of a 4x4)."""
    R = np.asarray(R, dtype=float)[:3, :3]
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        w = 0.25 * s
        x = (R[2, 1] - R[1, 2]) / s
        y = (R[0, 2] - R[2, 0]) / s
        z = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        w = (R[2, 1] - R[1, 2]) / s
        x = 0.25 * s
        y = (R[0, 1] + R[1, 0]) / s
        z = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        w = (R[0, 2] - R[2, 0]) / s
        x = (R[0, 1] + R[1, 0]) / s
        y = 0.25 * s
        z = (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        w = (R[1, 0] - R[0, 1]) / s
        x = (R[0, 2] + R[2, 0]) / s
        y = (R[1, 2] + R[2, 1]) / s
        z = 0.25 * s
    q = np.array([x, y, z, w])
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def pose_to_matrix(xyz: Sequence[float], quat_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0)) -> np.ndarray:
    """4x4 transform from a position and a quaternion ``(x, y, z, w)``."""
    T = np.eye(4)
    T[:3, :3] = quat_to_matrix(quat_xyzw)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def matrix_to_pose(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(xyz, quat_xyzw)`` of a 4x4 transform."""
    T = np.asarray(T, dtype=float)
    return T[:3, 3].copy(), matrix_to_quat(T[:3, :3])


def wxyz_to_xyzw(q_wxyz: Sequence[float]) -> tuple[float, float, float, float]:
    """Reorder a ``(w, x, y, z)`` quaternion (the authors' Eigen order) to our ``(x, y, z, w)``."""
    w, x, y, z = (float(v) for v in q_wxyz)
    return (x, y, z, w)


def rpy_to_matrix(rpy: Sequence[float]) -> np.ndarray:
    """3x3 rotation of URDF roll-pitch-yaw (fixed axes): ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def xyz_rpy_to_matrix(xyz: Sequence[float] = (0.0, 0.0, 0.0), rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 transform of a URDF ``<origin xyz=... rpy=...>``."""
    T = np.eye(4)
    T[:3, :3] = rpy_to_matrix(rpy)
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def planar(x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
    """Transform of a planar pose ``(x, y, yaw)`` (optionally lifted by ``z``)."""
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = (x, y, z)
    return T


def axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotations about a unit ``axis`` (3,) by ``angle`` (batch ``(N,)`` or scalar), Rodrigues' formula.

    Returns:
        ``(N, 4, 4)`` transforms for an array of angles, ``(4, 4)`` for a scalar.
    """
    angle = np.asarray(angle, dtype=float)
    scalar = angle.ndim == 0
    a = np.atleast_1d(angle)
    k = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    s = np.sin(a)[:, None, None]
    c = np.cos(a)[:, None, None]
    R = np.eye(3)[None] + s * K[None] + (1.0 - c) * (K @ K)[None]
    T = np.zeros((a.shape[0], 4, 4))
    T[:, :3, :3] = R
    T[:, 3, 3] = 1.0
    return T[0] if scalar else T


def axis_translation(axis: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Translations along a unit ``axis`` by ``distance`` (batch ``(N,)`` or scalar)."""
    d = np.asarray(distance, dtype=float)
    scalar = d.ndim == 0
    d1 = np.atleast_1d(d)
    T = np.tile(np.eye(4), (d1.shape[0], 1, 1))
    T[:, :3, 3] = d1[:, None] * np.asarray(axis, dtype=float)[None, :]
    return T[0] if scalar else T


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle) of a 3x3 rotation matrix (angle in [0, pi])."""
    R = np.asarray(R, dtype=float)[:3, :3]
    # the operations of np.clip(np.trace(R) ...) and np.linalg.norm(w) (= sqrt(w . w)) on Python
    # floats: the same results without numpy's per-call overhead (this runs every IK iteration)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    c = (r00 + r11 + r22 - 1.0) / 2.0
    cos = c if c != c else (-1.0 if c < -1.0 else (1.0 if c > 1.0 else c))
    w = np.array([r21 - r12, r02 - r20, r10 - r01])
    angle = float(np.arctan2(math.sqrt(w.dot(w)) / 2.0, cos))  # accurate near 0 and pi, unlike arccos
    if angle < 1e-9:
        return 0.5 * w
    if np.pi - angle < 1e-4:
        # near pi sin(angle) ~ 0: the axis from the symmetric part, (R + R^T) / 2 = cos I + (1 - cos) a a^T,
        # its sign taken from the skew part so that the result stays continuous across the switch
        B = ((R + R.T) / 2.0 - cos * np.eye(3)) / (1.0 - cos)
        i = int(np.argmax(np.diag(B)))
        k = B[:, i] / np.sqrt(max(B[i, i], 1e-12))
        k = k / np.linalg.norm(k)
        if np.dot(k, w) < 0:
            k = -k
        return angle * k
    return angle / (2.0 * np.sin(angle)) * w


def pose_error(A: np.ndarray, B: np.ndarray) -> tuple[float, float]:
    """Translation distance (m) and rotation angle (rad) between two 4x4 poses."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    dp = float(np.linalg.norm(A[:3, 3] - B[:3, 3]))
    dr = float(np.linalg.norm(rotation_log(A[:3, :3].T @ B[:3, :3])))
    return dp, dr


def jacobian_columns(axes: np.ndarray, origins: np.ndarray, prismatic: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Geometric Jacobian columns ``[v; ω]`` of a world point for joints given in the world frame.

    Column j is ``[a_j × (p - o_j); a_j]`` for a revolute joint and ``[a_j; 0]`` for a prismatic one,
    with the joint's world axis ``a_j`` (unit) and a point ``o_j`` on it.

    Args:
        axes: ``(k, 3)`` world joint axes.
        origins: ``(k, 3)`` world points on the axes.
        prismatic: ``(k,)`` booleans.
        point: the world point ``p``.

    Returns:
        ``(6, k)``.
    """
    a = np.asarray(axes, dtype=float).reshape(-1, 3).tolist()
    o = np.asarray(origins, dtype=float).reshape(-1, 3).tolist()
    pr = np.asarray(prismatic, dtype=bool).reshape(-1).tolist()
    p0, p1, p2 = np.asarray(point, dtype=float).reshape(3).tolist()
    # a × (p - o) on Python floats, column by column: numpy's per-call overhead costs more than the
    # arithmetic for these few columns, and this runs for every IK iteration and in trajopt's
    # collision linearisation for every contact
    cols = []
    for (a0, a1, a2), (o0, o1, o2), prismatic_j in zip(a, o, pr):
        if prismatic_j:
            cols.append((a0, a1, a2, 0.0, 0.0, 0.0))
        else:
            r0, r1, r2 = p0 - o0, p1 - o1, p2 - o2
            cols.append((a1 * r2 - a2 * r1, a2 * r0 - a0 * r2, a0 * r1 - a1 * r0, a0, a1, a2))
    return np.array(cols, dtype=float).reshape(-1, 6).T.copy()
