"""Per-state task functions: joint targets and link-pose targets with free axes.

These are the ``f_task`` of the paper's Eq. 4 and the closed-chain constraint ``h_chain`` of Eq. 3
(an object's base link held at its pose in the world), written as :class:`StateFunction` objects so
that :class:`~vkc_up.motion.trajopt.problem.StepTerm` can place them at any steps.

Pose error of link L at state q against target ``G = (R_g, p_g)``, expressed in the target frame::

    e_pos = R_gᵀ (p(q) - p_g),      e_rot = log(R_gᵀ R(q))            (rotation vector)

and its Jacobian ``de_pos = R_gᵀ J_v``, ``de_rot = J_r⁻¹(e_rot) R(q)ᵀ J_ω`` (J_r the right Jacobian
of SO(3); ``J_v``, ``J_ω`` the world-frame link Jacobian at the link origin). Free axes (e.g. yaw of
an object on a table, or rotation about the target's y axis for a place) drop rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.kinematics.se3 import rotation_log as so3_log  # re-exported: rotation vector of R
from vkc_up.motion.trajopt.problem import StateFunction

__all__ = [
    "JointTarget",
    "KinematicModel",
    "PoseError",
    "PoseTarget",
    "so3_log",
    "right_jacobian_inv",
]


@runtime_checkable
class KinematicModel(Protocol):
    """What trajopt needs from a kinematic model of the VKC (numpy FK or PyBullet).

    Attributes:
        joint_names: the planned joints, in the order of the trajectory columns.
    """

    joint_names: Sequence[str]

    def link_pose(self, link: str, q: np.ndarray) -> np.ndarray:
        """World pose (4x4) of ``link`` at state ``q``."""

    def link_jacobian(self, link: str, q: np.ndarray) -> np.ndarray:
        """(6, n) world-frame Jacobian [v of the link origin; ω] at ``q`` over ``joint_names``."""


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def right_jacobian_inv(phi: np.ndarray) -> np.ndarray:
    """Inverse right Jacobian of SO(3) at rotation vector phi."""
    theta = float(np.linalg.norm(phi))
    K = _skew(phi)
    if theta < 1e-6:
        return np.eye(3) + 0.5 * K + K @ K / 12.0
    coef = 1.0 / theta**2 - (1.0 + np.cos(theta)) / (2.0 * theta * np.sin(theta))
    return np.eye(3) + 0.5 * K + coef * (K @ K)


def _as_pose(target) -> np.ndarray:
    """4x4 from a 4x4 array or a (xyz, quat xyzw) pair."""
    if isinstance(target, (tuple, list)) and len(target) == 2:
        xyz = np.asarray(target[0], float).reshape(3)
        x, y, z, w = np.asarray(target[1], float).reshape(4) / np.linalg.norm(target[1])
        R = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = xyz
        return T
    T = np.asarray(target, float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise MotionError(f"pose target must be a 4x4 matrix or (xyz, quat xyzw), got shape {T.shape}")
    return T


class PoseError(StateFunction):
    """6-D pose error of ``link`` against ``target`` (target frame), free axes dropped.

    Args:
        kin: kinematic model of the VKC.
        link: the link whose pose is constrained (end-effector, held object, object base link).
        target: 4x4 world pose or (xyz, quat xyzw).
        free: six booleans [x, y, z, rx, ry, rz] in the target frame; True = unconstrained.
    """

    def __init__(self, kin: KinematicModel, link: str, target, free: Sequence[bool] = (False,) * 6) -> None:
        self.kin = kin
        self.link = link
        self.target = _as_pose(target)
        free = np.asarray(free, dtype=bool).reshape(-1)
        if free.shape != (6,):
            raise MotionError(f"pose target on link {link!r}: 'free' needs 6 flags [x y z rx ry rz], "
                              f"got {free.size}")
        if free.all():
            raise MotionError(f"pose target on link {link!r}: every axis is free, nothing to constrain")
        self.rows = np.flatnonzero(~free)
        self.dim = int(self.rows.size)

    def full(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unmasked 6-D error and its (6, n) Jacobian."""
        T = self.kin.link_pose(self.link, q)
        J = self.kin.link_jacobian(self.link, q)
        Rg, pg = self.target[:3, :3], self.target[:3, 3]
        R = T[:3, :3]
        e_pos = Rg.T @ (T[:3, 3] - pg)
        e_rot = so3_log(Rg.T @ R)
        Jp = Rg.T @ J[:3]
        Jr = right_jacobian_inv(e_rot) @ R.T @ J[3:]
        return np.concatenate([e_pos, e_rot]), np.vstack([Jp, Jr])

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e, J = self.full(q)
        return e[self.rows], J[self.rows]


class PoseTarget(StateFunction):
    """Box-tolerance pose goal: ``|e_i| - tol_i <= 0`` for every constrained axis (two rows each).

    This is the element-wise form of Eq. 4, ``(f_task(q_T) - g)_i² <= ξ_i`` with ``tol_i = sqrt(ξ_i)``.

    Args:
        kin, link, target, free: as :class:`PoseError`.
        pos_tol: position tolerance (m), scalar or (3,).
        rot_tol: rotation tolerance (rad, per rotation-vector component), scalar or (3,).
    """

    def __init__(self, kin: KinematicModel, link: str, target, free: Sequence[bool] = (False,) * 6,
                 pos_tol: float | Sequence[float] = 1e-3, rot_tol: float | Sequence[float] = 1e-2) -> None:
        self.err = PoseError(kin, link, target, free)
        tol = np.concatenate([np.broadcast_to(np.asarray(pos_tol, float), (3,)),
                              np.broadcast_to(np.asarray(rot_tol, float), (3,))])
        if np.any(~np.isfinite(tol)) or np.any(tol < 0):
            raise MotionError(f"pose target on link {link!r}: tolerances must be >= 0, got {tol.tolist()}")
        self.tol = tol[self.err.rows]
        self.dim = 2 * self.err.dim
        self.link = link

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e, J = self.err(q)
        return np.concatenate([e - self.tol, -e - self.tol]), np.vstack([J, -J])


class JointTarget(StateFunction):
    """Joint-value goal ``|q_j - g_j| <= tol_j`` for a subset of joints (e.g. an object's joint).

    Args:
        joint_names: all planned joints (trajectory columns).
        targets: joint name -> goal value.
        tol: tolerance, scalar or per-target mapping (the authors use ±0.05).
    """

    def __init__(self, joint_names: Sequence[str], targets: dict[str, float],
                 tol: float | dict[str, float] = 0.05) -> None:
        joint_names = list(joint_names)
        if not targets:
            raise MotionError("joint target: no joints given")
        self.idx = []
        vals, tols = [], []
        for name, v in targets.items():
            if name not in joint_names:
                raise MotionError(f"joint target: joint {name!r} is not among the planned joints {joint_names}")
            t = tol[name] if isinstance(tol, dict) else tol
            if not np.isfinite(v) or not np.isfinite(t) or t < 0:
                raise MotionError(f"joint target: joint {name!r} has value {v!r} / tolerance {t!r}")
            self.idx.append(joint_names.index(name))
            vals.append(float(v))
            tols.append(float(t))
        self.idx = np.array(self.idx)
        self.goal = np.array(vals)
        self.tol = np.array(tols)
        self.n = len(joint_names)
        self.dim = 2 * len(self.idx)
        self.targets = dict(targets)

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e = q[self.idx] - self.goal
        J = np.zeros((len(self.idx), self.n))
        J[np.arange(len(self.idx)), self.idx] = 1.0
        return np.concatenate([e - self.tol, -e - self.tol]), np.vstack([J, -J])
