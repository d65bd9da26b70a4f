"""Parametric robot and object models, and the URDF files they write into ``urdf/``.

Regenerate every file with one command::

    python -m vkc_up.kinematics.models            # writes <repo>/urdf/*.urdf
    python -m vkc_up.kinematics.models --out DIR  # somewhere else

``tests/kinematics/test_kin_models.py`` fails when a written file is stale.

Robot (:mod:`vkc_up.kinematics.models.husky_ur5e`): ``urdf/husky_ur5e.urdf``, root
``base_footprint``, end-effector :data:`EE_LINK` = ``ur_arm_ee_link`` (x = approach axis), tool
centre point :data:`TCP_LINK` = ``gripper_tcp_link`` (0.2 m ahead), arm joints :data:`ARM_JOINTS`,
the authors' home configuration :data:`HOME`.
"""

from __future__ import annotations

import os
from pathlib import Path

from vkc_up.kinematics.models.husky_ur5e import (
    ARM_JOINTS,
    EE_LINK,
    HOME,
    ROOT_LINK,
    TCP_LINK,
    husky_ur5e,
)

#: The repository's ``urdf/`` directory (the default output of :func:`write_models`).
URDF_DIR = Path(__file__).resolve().parents[3] / "urdf"


def default_models() -> dict:
    """``{file stem: KinematicTree}`` of every model written to ``urdf/``."""
    return {"husky_ur5e": husky_ur5e()}


def write_models(out_dir: str | os.PathLike | None = None) -> dict[str, Path]:
    """Write every default model as ``<out_dir>/<stem>.urdf`` (default :data:`URDF_DIR`).

    Returns:
        ``{stem: path}``.
    """
    from vkc_up.kinematics.urdf_io import write_urdf

    out = Path(URDF_DIR if out_dir is None else out_dir)
    return {stem: write_urdf(tree, out / f"{stem}.urdf") for stem, tree in default_models().items()}


def model_path(stem: str) -> Path:
    """Path of a written model in :data:`URDF_DIR` (e.g. ``model_path("husky_ur5e")``)."""
    return URDF_DIR / f"{stem}.urdf"


__all__ = [
    "ARM_JOINTS",
    "EE_LINK",
    "HOME",
    "ROOT_LINK",
    "TCP_LINK",
    "URDF_DIR",
    "default_models",
    "husky_ur5e",
    "model_path",
    "write_models",
]
