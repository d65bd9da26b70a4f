"""One call from URDF files to a VKC URDF and its joint map (what ``vkc-up chain`` does).

Example::

    from vkc_up.kinematics.export import export_chain
    vkc, jmap = export_chain("urdf/husky_ur5e.urdf", "out/vkc.urdf",
                             object="urdf/cabinet.urdf", attach="cabinet_handle_link",
                             grasp=((-0.2, 0, 0), (0, 0, 0, 1)),
                             object_pose=((0, -2.3, 0), (0, 0, -0.707, 0.707)))
    # out/vkc.urdf (root "world", load with useFixedBase=True) and out/vkc.json (the JointMap)
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from vkc_up.errors import KinematicsError
from vkc_up.kinematics.joint_map import JointMap
from vkc_up.kinematics.urdf_io import load_urdf
from vkc_up.kinematics.vkc import VirtualBaseOptions, VirtualKinematicChain


def export_chain(
    robot: str | os.PathLike,
    out: str | os.PathLike,
    *,
    object: str | os.PathLike | None = None,
    attach: str | None = None,
    grasp=None,
    object_pose=None,
    object_q: Mapping[str, float] | None = None,
    robot_q: Mapping[str, float] | None = None,
    base_pose: Sequence[float] = (0.0, 0.0, 0.0),
    ee_link: str | None = None,
    object_name: str | None = None,
    prefix: str | None = None,
    joint_type: str = "fixed",
    axis: Sequence[float] = (0.0, 0.0, 1.0),
    base: VirtualBaseOptions | None = None,
    map_path: str | os.PathLike | None = None,
) -> tuple[VirtualKinematicChain, JointMap]:
    """Build a VKC from a robot URDF (and optionally one object URDF) and write it.

    Args:
        robot: robot URDF.
        out: the VKC URDF to write; the joint map goes to ``map_path`` (default ``out`` with ``.json``).
        object: object URDF; ``None`` writes the robot on its virtual base.
        attach: the object's attach link (required with ``object``).
        grasp: attach link -> EE transform (``(xyz, quat_xyzw)``, 7 numbers or 4x4); ``None`` keeps the
            relative pose of the given robot and object states.
        object_pose: world pose of the object's root link (identity if ``None``).
        object_q, robot_q: joint values by name (in each model's own convention).
        base_pose: ``(x, y, yaw)`` of the virtual base.
        ee_link: robot end-effector link (default ``ur_arm_ee_link``).
        object_name: the object's name in the joint map (default: its URDF ``<robot name>``).
        prefix: prefix for the object's link / joint names (if they clash with the robot's).
        joint_type, axis: the attachment joint (``fixed``, ``revolute``, ``prismatic``).
        base: virtual-base limits.
        map_path: where to write the joint map.

    Returns:
        The chain and its joint map.

    Raises:
        UrdfError: a URDF cannot be read.
        KinematicsError: ``object`` without ``attach`` (or the reverse), unknown links or joints.
    """
    if (object is None) != (attach is None):
        raise KinematicsError("give both an object URDF and its attach link, or neither")
    vkc = VirtualKinematicChain(load_urdf(robot), ee_link=ee_link, base=base, base_pose=base_pose, robot_q=robot_q)
    if object is not None:
        tree = load_urdf(object)
        name = object_name or tree.name
        vkc.add_object(name, tree, pose=object_pose, q=object_q, prefix=prefix)
        link = (prefix or "") + attach
        vkc.attach(name, link, grasp=grasp, joint_type=joint_type, axis=axis)
    jm = vkc.to_urdf(Path(out), map_path=map_path)
    return vkc, jm
