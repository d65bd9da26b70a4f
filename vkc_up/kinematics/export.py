"""One call from URDF files to a VKC URDF and its joint map (what ``vkc-up chain`` does).

Example::

    from vkc_up.kinematics.export import export_chain
    vkc, jmap = export_chain("urdf/husky_ur5e.urdf", "out/vkc.urdf", ee_link="ur_arm_ee_link",
                             object="urdf/cabinet.urdf", attach="cabinet_handle_link",
                             grasp=((-0.2, 0, 0), (0, 0, 0, 1)),
                             object_pose=((0, -2.3, 0), (0, 0, -0.707, 0.707)))
    # out/vkc.urdf (root "world", load with useFixedBase=True) and out/vkc.json (the JointMap)
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from vkc_up.atomic_io import atomic_target
from vkc_up.errors import KinematicsError
from vkc_up.kinematics.joint_map import JointMap
from vkc_up.kinematics.tree import KinematicTree
from vkc_up.kinematics.urdf_io import load_urdf, to_urdf_string
from vkc_up.kinematics.vkc import VirtualBaseOptions, VirtualKinematicChain


def joint_map_path(out: str | os.PathLike, map_path: str | os.PathLike | None = None) -> Path:
    """Where :func:`export_chain` writes the joint map: ``map_path``, else ``out`` with ``.json``."""
    return Path(map_path) if map_path is not None else Path(out).with_suffix(".json")


#: the comment every URDF :func:`write_chain` writes carries: an existing ``out`` without it is a file this
#: tool did not write, which is not replaced unless asked (``force``)
CHAIN_MARK = "<!-- a virtual kinematic chain written by vkc_up -->"


def _written_by_us(path: Path) -> bool:
    """Whether the file ``path`` starts (within its first 4 KiB) with :data:`CHAIN_MARK`."""
    try:
        with open(path, "rb") as fh:
            return CHAIN_MARK.encode() in fh.read(4096)
    except OSError:
        return False


def check_targets(out: str | os.PathLike, map_path: str | os.PathLike | None = None,
                  force: bool = False) -> tuple[Path, Path]:
    """The URDF and joint-map paths, refused if writing them would destroy something.

    Raises:
        KinematicsError: a target is a folder; the map path is the URDF path (``--out v.json`` without
            ``--map``, or ``--map`` equal to ``--out``); the map path names an existing file that is not a
            joint map; unless ``force``, the URDF path names an existing file (or a special file) that is
            not a chain this tool wrote (:data:`CHAIN_MARK`).
    """
    urdf, jmap = Path(out), joint_map_path(out, map_path)
    for label, p in (("URDF", urdf), ("joint map", jmap)):
        if p.is_dir():
            raise KinematicsError(f"{p}: the {label} path is a folder")
    a, b = os.path.abspath(urdf), os.path.abspath(jmap)
    if a == b:
        raise KinematicsError(f"{urdf}: the joint map would overwrite the URDF; give a different map path"
                              + (" (--map)" if map_path is None else ""))
    if a.startswith(b + os.sep) or b.startswith(a + os.sep):
        raise KinematicsError(f"{urdf} and {jmap}: one output would be a folder holding the other")
    if not force and (urdf.exists() or urdf.is_symlink()) and not (urdf.is_file() and _written_by_us(urdf)):
        raise KinematicsError(f"{urdf}: exists and is not a chain URDF vkc_up wrote; not replacing it "
                              f"(--force replaces it)")
    if jmap.exists():
        try:
            JointMap.load(jmap)
        except KinematicsError:
            raise KinematicsError(f"{jmap}: exists and is not a joint map; not overwriting it") from None
    return urdf, jmap


def write_chain(vkc: VirtualKinematicChain, out: str | os.PathLike,
                map_path: str | os.PathLike | None = None, force: bool = False) -> JointMap:
    """Write the chain's URDF and its joint map, both or neither (each through a unique temporary file
    beside its target).

    Raises:
        KinematicsError: see :func:`check_targets`.
        OSError: a target folder cannot be created or written.
    """
    urdf, jmap = check_targets(out, map_path, force)
    jm = vkc.joint_map()
    made = {*_missing_folders(urdf.parent), *_missing_folders(jmap.parent)}
    try:
        urdf.parent.mkdir(parents=True, exist_ok=True)
        jmap.parent.mkdir(parents=True, exist_ok=True)
        declaration, _, rest = to_urdf_string(vkc.tree, mesh_dir=str(urdf.resolve().parent)).partition("\n")
        text = f"{declaration}\n{CHAIN_MARK}\n{rest}"
        with atomic_target(urdf) as tmp_urdf, atomic_target(jmap) as tmp_map:
            Path(tmp_urdf).write_text(text, encoding="utf-8")
            Path(tmp_map).write_text(json.dumps(jm.to_dict(), indent=2) + "\n", encoding="utf-8")
    except BaseException:
        for folder in sorted(made, key=lambda p: len(p.parts), reverse=True):  # deepest first
            try:
                folder.rmdir()
            except OSError:
                pass
        raise
    return jm


def _missing_folders(folder: Path) -> list[Path]:
    """``folder`` and its ancestors that do not exist yet (what ``mkdir(parents=True)`` would make)."""
    out = []
    while not folder.exists() and folder.parent != folder:
        out.append(folder)
        folder = folder.parent
    return out


def export_chain(
    robot: str | os.PathLike | KinematicTree,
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
    force: bool = False,
) -> tuple[VirtualKinematicChain, JointMap]:
    """Build a VKC from a robot URDF (and optionally one object URDF) and write it.

    Args:
        robot: robot URDF, or its tree (e.g. a robot description's planning tree).
        out: the VKC URDF to write; the joint map goes to ``map_path`` (default ``out`` with ``.json``).
        object: object URDF; ``None`` writes the robot on its virtual base.
        attach: the object's attach link (required with ``object``).
        grasp: attach link -> EE transform (``(xyz, quat_xyzw)``, 7 numbers or 4x4); ``None`` keeps the
            relative pose of the given robot and object states.
        object_pose: world pose of the object's root link (identity if ``None``).
        object_q, robot_q: joint values by name (in each model's own convention).
        base_pose: ``(x, y, yaw)`` of the virtual base.
        ee_link: robot end-effector link; required (a URDF does not say which link is the hand: a robot
            file's ``ee_link`` does).
        object_name: the object's name in the joint map (default: its URDF ``<robot name>``).
        prefix: prefix for the object's link / joint names (if they clash with the robot's).
        joint_type, axis: the attachment joint (``fixed``, ``revolute``, ``prismatic``).
        base: virtual-base limits.
        map_path: where to write the joint map.
        force: replace an existing ``out`` that is not a chain URDF this tool wrote.

    Returns:
        The chain and its joint map.

    Raises:
        UrdfError: a URDF cannot be read.
        KinematicsError: ``object`` without ``attach`` (or the reverse), no ``ee_link`` (the message
            lists the robot's leaf links), unknown links or joints, or
            targets that would overwrite each other or a file that is not a joint map
            (:func:`check_targets`).
    """
    if (object is None) != (attach is None):
        raise KinematicsError("give both an object URDF and its attach link, or neither")
    check_targets(out, map_path, force)
    tree = robot if isinstance(robot, KinematicTree) else load_urdf(robot)
    if ee_link is None:
        raise KinematicsError(f"{tree.source}: a URDF does not say which link is the end-effector: give it "
                              f"(--ee LINK) or use a robot description; leaf links: {', '.join(tree.leaf_links)}")
    vkc = VirtualKinematicChain(tree, ee_link=ee_link, base=base, base_pose=base_pose, robot_q=robot_q)
    if object is not None:
        tree = load_urdf(object)
        name = object_name or tree.name
        vkc.add_object(name, tree, pose=object_pose, q=object_q, prefix=prefix)
        link = (prefix or "") + attach
        vkc.attach(name, link, grasp=grasp, joint_type=joint_type, axis=axis)
    return vkc, write_chain(vkc, out, map_path, force)
