"""A robot is data: :class:`RobotDescription` and :func:`load_robot` read a robot YAML file.

A robot file (YAML) names::

    name: panda                                   # default: the file's stem
    urdf: pybullet_data:franka_panda/panda.urdf   # path (relative to this file), pybullet_data:<rel>,
                                                  # package://pkg/rel, or vkc_up:<model> (a built-in)
    srdf: panda.srdf                              # optional; its group_states merge into configurations
    group: [panda_joint1, ..., panda_joint7]      # or an SRDF group name
    ee_link: panda_hand
    tool: {xyz: [0, 0, 0.105], rpy: [0, 0, 0], approach: [0, 0, 1], closing: [0, 1, 0]}
    base: {link: panda_link0, z: 0.45, replaces: []}  # the root link the virtual planar base moves,
                                                  # its height, and the joints it stands for (wheels)
    home: {panda_joint4: -2.0, ...}
    start: {panda_finger_joint1: 0.04}            # held values of joints outside the group
    hand: {joints: [panda_finger_joint1], width: 0.08}   # the gripper: joints with open / closed
                                                  # values, contact links, width (robots.hand); or
                                                  # {end_effector: hand}: an SRDF end effector
    configurations: {ready: {...}}                # goto-vkc targets
    collision:                                    # a list replaces the link's collision shapes,
      panda_link0: {add: [{box: [0.6, 0.5, 0.45], xyz: [0, 0, -0.225], visual: true}]}   # add: adds
    limits: {default: {acceleration: 2.0, jerk: 20.0}, panda_joint1: {velocity: 2.0}}   # file wins over URDF
    mimic: {finger2_joint: {joint: finger_joint, multiplier: -1}}   # the URDF's <mimic>, for joints the
                                                  # URDF leaves free (a hand's coupled segments)
    layout: {table_height: 0.55, standoff: 0.65}  # optional: generated tables, base standoff and
                                                  # IK base seed radius (seed_radius; default: from
                                                  # the reach model, robots.layout)

The home posture is taken joint by joint from ``home`` (joint values, or the name of a configuration
such as an SRDF group state: ``home: ready``), else from the SRDF / ``configurations`` state named
``home``, else 0 clipped into the joint's limits. An SRDF group state becomes a configuration if it
sets only group joints, or, restricted to the group, if it sets all of them (a state of arm + hand).

Only the group's joints move; every other movable joint of the URDF (fingers, wheels listed in
``base.replaces``, a head) is held at its ``start`` value (default 0 clipped into its limits) and
becomes a fixed joint of :meth:`RobotDescription.planning_tree`, so the VKC built from a description
has exactly the virtual base and the group as its joints, whatever the robot.

Published files are read as they are: a geometry-less ``world`` root fixed to the base link is
dropped (the virtual base takes the world joint's place); an SRDF ``virtual_joint`` (planar, floating
or fixed) must hold the base link, the root, and a group may name it; mimic joints follow their
drivers and are neither group nor held joints (a held driver holds its mimics); SRDF groups are checked
when the file uses them (``group``, the hand's end effector), the others and skipped elements are
:attr:`RobotDescription.warnings`.

The tool frame is the TCP's pose in the EE link (``tool.xyz`` / ``tool.rpy``) plus two unit axes in
the TCP frame: ``approach`` (the direction the hand moves in to grasp) and ``closing`` (the direction
the fingers close along). A grasp written for the *canonical* tool frame (x = approach, y = closing,
origin at the TCP) carries over to any hand through :meth:`ToolFrame.ee_grasp`.

Shipped names (``husky_ur5e``, ``panda``, ...) resolve to ``vkc_up/data/robots/<name>.yaml``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

from vkc_up import input_files
from vkc_up.errors import RobotError, brief
from vkc_up.robots import schema
from vkc_up.robots.model import RobotDescription
from vkc_up.robots.schema import Where

__all__ = ["SHIPPED_DIR", "RobotDescription", "load_robot", "robot_file", "shipped_robots", "task_robot"]

#: Folder of the shipped robot files.
SHIPPED_DIR = Path(__file__).resolve().parent.parent / "data" / "robots"

#: Task-spec ``robot.params`` of a shipped robot that select another shipped file: the task format
#: predates robot files and chose the Husky's box footprint with the model generator's parameter.
PARAM_VARIANTS: Mapping[tuple[str, tuple[tuple[str, Any], ...]], str] = {
    ("husky_ur5e", (("collision", "cylinder"),)): "husky_ur5e",
    ("husky_ur5e", (("collision", "box"),)): "husky_ur5e_box",
}


def shipped_robots() -> list[str]:
    """Names of the shipped robot files."""
    return sorted(p.stem for p in SHIPPED_DIR.glob("*.yaml"))


def robot_file(path_or_name: str | os.PathLike) -> Path:
    """The robot file for a path or a shipped name.

    Raises:
        RobotError: neither an existing file nor a shipped name.
    """
    text = str(path_or_name)
    if text in shipped_robots():
        return SHIPPED_DIR / f"{text}.yaml"
    p = Path(text).expanduser()
    if p.is_file():
        return p
    if os.path.lexists(p):  # there, but a FIFO, a device, a folder or a dangling link: say which
        input_files.check_regular_file(p, "robot", input_files.MAX_ROBOT_FILE_BYTES, RobotError)
    raise RobotError(f"robot {brief(text)} is neither a robot file nor a shipped robot "
                     f"(shipped: {', '.join(shipped_robots())})")


def load_robot(path_or_name: str | os.PathLike) -> RobotDescription:
    """Read and check a robot file (a path, or a shipped name such as ``husky_ur5e``).

    Raises:
        RobotError: an unknown key, a malformed value, a URDF that does not load (kinematic loop,
            missing mesh file: the message names the path tried), an SRDF naming links the URDF lacks,
            a group with no joint, an end-effector outside the group's chain, a planar base on a robot
            whose root is fixed to the world, a home or configuration value outside the joint limits.
    """
    import yaml

    path = robot_file(path_or_name)
    where = Where(str(path))
    try:
        text = input_files.read_text(path, "robot", input_files.MAX_ROBOT_FILE_BYTES, RobotError)
        data = input_files.load_yaml(text)
    except yaml.YAMLError as err:
        raise where.error(f"not valid YAML: {input_files.yaml_error_text(err)[:160]}") from None
    # a file that is no robot file at all is described, not quoted (it may be a file not ours to show)
    if data is not None and not isinstance(data, Mapping):
        raise where.error(f"not a robot file: the YAML holds a {type(data).__name__}, not a mapping of keys")
    if isinstance(data, Mapping) and data and not set(map(str, data)) & set(schema.TOP_KEYS):
        raise where.error(f"not a robot file: none of its {len(data)} key(s) is a robot file's "
                          f"(urdf, group, ee_link, ...)")
    data = schema.mapping(data, where, schema.TOP_KEYS)
    for key in ("urdf", "group", "ee_link"):
        if key not in data:
            raise where.error(f"missing key {key!r}")
    from vkc_up.robots.sections import description

    return description(data, path, where)




def task_robot(model: str, params: Mapping[str, Any] | None = None) -> RobotDescription:
    """The robot a task spec names: ``model`` is a shipped name or a robot file path; ``params`` may
    only select a shipped variant (:data:`PARAM_VARIANTS`, e.g. ``husky_ur5e`` + ``{collision: box}``).

    Descriptions are immutable, so one loaded file is shared by every caller until the file changes.

    Raises:
        RobotError: an unknown robot or file, a bad robot file, or ``params`` that select no variant.
    """
    if params:
        key = (str(model), tuple(sorted(dict(params).items())))
        if key not in PARAM_VARIANTS:
            raise RobotError(f"robot {brief(str(model))}: params {dict(params)!r} select no shipped variant "
                             "(a robot file describes its collision geometry itself)")
        model = PARAM_VARIANTS[key]
    path = robot_file(model).resolve()
    stat = path.stat()
    return _cached_robot(str(path), stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=16)
def _cached_robot(path: str, mtime_ns: int, size: int) -> RobotDescription:
    """:func:`load_robot` of one version of a file (the stamp is part of the key)."""
    return load_robot(path)
