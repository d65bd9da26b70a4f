"""Where task generators put tables and pre-sampled base poses for a robot: its task layout.

The conventional encoding needs a base pose per place, and a generated scene needs tables the arm can
reach over. Both depend on the robot: a UR5e on a Husky reaches a 0.55 m table top from 0.8 m, a
Panda on its pedestal from less. A robot file may state them (``layout: {table_height: ..., standoff:
...}``, e.g. numbers tuned by hand for the robot); otherwise they come from the reach model
(:mod:`vkc_up.robots.reach`):

* ``table_height``: the generator's own height when the TCP reaches the grasp height above it,
  else the highest table whose grasp height it reaches;
* ``seed_radius``: see :func:`seed_radius` (the motion layer's whole-body IK seeds, not the tables);
* ``standoff`` (horizontal distance from the base's origin to the grasp point):
  :data:`STANDOFF_FRACTION` of the largest horizontal reach at the grasp height. The reach model
  ignores orientation, and a top-down grasp at full stretch is rare, so the base stands well inside
  the reach; the fraction also leaves room for the base's footprint in front of a small table.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

from vkc_up import input_files
from vkc_up.errors import RobotError
from vkc_up.robots import schema

if TYPE_CHECKING:
    from vkc_up.robots.model import RobotDescription
    from vkc_up.robots.reach import ReachModel

#: Part of the largest horizontal reach at the grasp height at which a derived standoff stands.
STANDOFF_FRACTION = 0.7


def seed_radius(robot: "RobotDescription") -> float:
    """How far from an IK target (m) whole-body IK seeds may put the robot's base: its file's
    ``layout.seed_radius``, else the largest horizontal TCP reach plus the TCP's distance from the
    end effector.

    A seed's base further away than the arm reaches only costs iterations; the targets are the end
    effector's pose or a held object's root, about the TCP offset beyond the TCP, hence the sum.
    """
    given = robot.layout.get("seed_radius")
    if given is not None:
        return float(given)
    tcp = robot.tool.tcp[:3, 3]
    return float(_reach(robot).max_reach + math.hypot(*tcp))


@dataclass(frozen=True)
class TableLayout:
    """Tables and base poses a generator uses for one robot.

    Attributes:
        table_height: height of the table tops (m).
        standoff: horizontal distance (m) from the base's origin to the grasp point on a table.
    """

    table_height: float
    standoff: float


@lru_cache(maxsize=16)
def _reach(robot: "RobotDescription") -> "ReachModel":
    """The robot's reach model (descriptions are immutable and hashed by identity)."""
    from vkc_up.robots.reach import reach_model

    return reach_model(robot)


def declared_layout(robot: str | os.PathLike) -> dict[str, float]:
    """The ``layout`` section of a robot file (a path or a shipped name), read without its URDF, so a
    generator whose robot states its layout builds no robot model. A file that is not valid YAML
    gives ``{}``; loading the robot then reports it.

    Raises:
        RobotError: not a robot file nor a shipped name, or a malformed ``layout`` section.
    """
    import yaml

    from vkc_up.robots.description import robot_file

    path = robot_file(robot)
    where = schema.Where(str(path))
    try:
        data = input_files.load_yaml(
            input_files.read_text(path, "robot", input_files.MAX_ROBOT_FILE_BYTES, RobotError))
    except yaml.YAMLError:
        return {}
    if not isinstance(data, dict):
        return {}
    return schema.layout_values(data.get("layout"), where / "layout")


def table_layout(robot: "RobotDescription | str | os.PathLike", table_height: float,
                 grasp_height: float) -> TableLayout:
    """The layout of tables for ``robot``: its file's ``layout`` values, the rest from its reach model.

    Args:
        robot: the robot, or its file / shipped name (loaded only if its file lacks a layout value).
        table_height: the generator's table height (kept if the robot reaches over it).
        grasp_height: height of the grasp point above the table top (m).

    Raises:
        RobotError: not a valid robot, or its TCP reaches no height a table could stand at.
    """
    if isinstance(robot, (str, os.PathLike)):
        given = declared_layout(robot)
        if all(k in given for k in schema.TABLE_KEYS):
            return TableLayout(float(given["table_height"]), float(given["standoff"]))
        from vkc_up.robots.description import task_robot

        robot = task_robot(str(robot))
    given = robot.layout
    height = given.get("table_height")
    if height is None:
        height = _reachable_table(robot, table_height, grasp_height)
    standoff = given.get("standoff")
    if standoff is None:
        from vkc_up.robots.reach import base_ring

        _r_min, r_max = base_ring((0.0, 0.0, height + grasp_height), _reach(robot))
        standoff = STANDOFF_FRACTION * r_max
    return TableLayout(float(height), float(standoff))


def _reachable_table(robot: "RobotDescription", table_height: float, grasp_height: float) -> float:
    reach = _reach(robot)
    if reach.band_of(table_height + grasp_height) is not None:
        return table_height
    filled = [i for i, c in enumerate(reach.counts) if c and reach.z0 + i * reach.band >= grasp_height]
    below = [i for i in filled if reach.z0 + (i + 0.5) * reach.band - grasp_height < table_height]
    if not below:
        lo, hi = reach.heights
        raise RobotError(f"{robot.name}: its TCP reaches heights {lo:.2f}..{hi:.2f} m, no table top "
                         f"{grasp_height:.2f} m below one of them")
    return round(reach.z0 + (below[-1] + 0.5) * reach.band - grasp_height, 3)
