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

The arena's cube, stick and grasps (:func:`arena_layout`) follow the robot's hand opening, and for a
robot without a hand its sampled top-down reach (:func:`lowest_top_grasp`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from vkc_up import input_files
from vkc_up.errors import RobotError
from vkc_up.robots import schema

if TYPE_CHECKING:
    from vkc_up.robots.model import RobotDescription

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
    from vkc_up.robots.reach import robot_reach

    tcp = robot.tool.tcp[:3, 3]
    return float(robot_reach(robot).model.max_reach + math.hypot(*tcp))


@dataclass(frozen=True)
class TableLayout:
    """Tables and base poses a generator uses for one robot.

    Attributes:
        table_height: height of the table tops (m).
        standoff: horizontal distance (m) from the base's origin to the grasp point on a table.
    """

    table_height: float
    standoff: float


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
        from vkc_up.robots.reach import base_ring, robot_reach

        _r_min, r_max = base_ring((0.0, 0.0, height + grasp_height), robot_reach(robot).model)
        standoff = STANDOFF_FRACTION * r_max
    return TableLayout(float(height), float(standoff))


def _reachable_table(robot: "RobotDescription", table_height: float, grasp_height: float) -> float:
    from vkc_up.robots.reach import robot_reach

    reach = robot_reach(robot).model
    if reach.band_of(table_height + grasp_height) is not None:
        return table_height
    filled = [i for i, c in enumerate(reach.counts) if c and reach.z0 + i * reach.band >= grasp_height]
    below = [i for i in filled if reach.z0 + (i + 0.5) * reach.band - grasp_height < table_height]
    if not below:
        lo, hi = reach.heights
        raise RobotError(f"{robot.name}: its TCP reaches heights {lo:.2f}..{hi:.2f} m, no table top "
                         f"{grasp_height:.2f} m below one of them")
    return round(reach.z0 + (below[-1] + 0.5) * reach.band - grasp_height, 3)


#: The arena as the authors laid it out for the Husky: a 0.2 m cube 1.3 m under the 0.8 m table, a
#: 0.5 m stick 0.1 m thick grasped along its length from its far end, 5 cm over the cube when it
#: fetches it (:func:`vkc_up.scene.generators.arena`).
AUTHORS_CUBE = 0.2
AUTHORS_STICK = (0.5, 0.1)
#: The largest cube the arena takes: it must pass between the cabinet's shelves (0.43 m apart).
MAX_ARENA_CUBE = 0.4
#: Gap (m) between the cube's top and the stick held over it, and spare opening each side of what
#: a hand holds.
TOOL_GAP = 0.05
HAND_SPARE = 0.01
#: Distance (m) of the hand's TCP from the stick's far end, and of the cube's centre inside the front
#: edge of the table it lies under: the stick's length less that, less room for the hand in front of
#: the edge, so only the stick goes under the table.
STICK_GRIP = 0.1
HAND_ROOM = 0.15
#: The smallest cube (and stick thickness) the arena takes (m).
MIN_ARENA_CUBE = 0.03
#: Height (m) a robot without a hand is asked to reach above its lowest sampled top-down TCP.
REACH_MARGIN = 0.05
#: How far (m) from its base axis a floor grasp must be: beyond the shipped bases (0.25-0.33 m half-wide).
FLOOR_DISTANCE = 0.3
#: Tilt (rad) of the approach from straight down that still counts as a top-down grasp (sampled
#: reach), and that a floor grasp's refined reach allows (:func:`lowest_hand_tcp`).
TOP_TILT = 0.15
STRAIGHT_DOWN = 0.02


@dataclass(frozen=True)
class ArenaLayout:
    """The arena's sizes for one robot (:func:`arena_layout`); the defaults are the authors'.

    Attributes:
        cube_size: edge of the cube ``marker0`` (m).
        stick_length, stick_thickness: the stick's box (m).
        top_grasps: False: the authors' grasps (the stick along its length, the cube's centre);
            True: both from above, the stick's TCP ``stick_tcp`` m over its centre line
            :data:`STICK_GRIP` from its far end, the cube's ``cube_tcp`` m over its centre.
        stick_tcp, cube_tcp: heights (m) of the TCP above the stick's / cube's centre.
        under: the cube's centre inside the front edge of the table it lies under (m).
    """

    cube_size: float = AUTHORS_CUBE
    stick_length: float = AUTHORS_STICK[0]
    stick_thickness: float = AUTHORS_STICK[1]
    top_grasps: bool = False
    stick_tcp: float = 0.0
    cube_tcp: float = 0.0
    under: float = 1.3

    @property
    def stick_over_cube(self) -> float:
        """Height (m) of the stick's centre line over the cube's centre when it fetches it."""
        return self.cube_size / 2.0 + TOOL_GAP + self.stick_thickness / 2.0


def _up5(x: float) -> float:
    return math.ceil(round(x / 0.05, 6)) * 0.05


@lru_cache(maxsize=16)
def lowest_top_grasp(robot: "RobotDescription", distance: float = FLOOR_DISTANCE) -> float:
    """The lowest TCP height (m) of the robot's sampled configurations (:func:`reach_samples`) whose
    approach points down (within :data:`TOP_TILT`) at ``distance`` or more from the base axis; inf
    if none does."""
    from vkc_up.robots.reach import robot_reach

    s = robot_reach(robot).samples
    down = s.tcp[:, 2, 0] <= -math.cos(TOP_TILT)
    far = np.hypot(s.tcp[:, 0, 3], s.tcp[:, 1, 3]) >= distance
    z = s.tcp[down & far & (s.tcp[:, 2, 3] >= 0.0), 2, 3]
    return float(z.min()) if len(z) else math.inf


def arena_layout(robot: "RobotDescription") -> ArenaLayout:
    """The arena laid out for ``robot``: both grasps from above; the cube as wide as its hand holds
    with :data:`HAND_SPARE` each side (at most the authors' 0.2 m), the stick as thick; a robot
    without a described hand (a point TCP) grasps the top faces of the cube and the stick and gets a
    cube tall enough that both are within its reach (at least the authors' size). The cube lies far enough
    under the table for the stick alone to reach it.

    Two bounds of the reach: the sampled one (:func:`lowest_top_grasp`), conservative, sizes the cube
    of a robot without a hand, so its arm works inside its range; random samples rarely reach the
    workspace's edge (the Panda on its 0.45 m pedestal samples no top-down TCP below 0.26 m, yet picks
    the 6 cm cube off the floor), so a hand is refused only on the refined one
    (:func:`lowest_hand_tcp`, a local search to the edge): when even that cannot bring the TCP
    down to a top grasp of the cube on the floor (a pick tries the cube's top grasps first, and its
    four candidates are all top grasps, :mod:`vkc_up.motion.grasp_candidates`).

    Raises:
        TaskSpecError: the hand opens too little for a :data:`MIN_ARENA_CUBE` cube or does not
            reach down to the cube on the floor, or a robot
            without a hand needs a cube taller than the cabinet takes (:data:`MAX_ARENA_CUBE`);
            the message says which and by how much.
    """
    from vkc_up.errors import TaskSpecError

    label = f"task 'arena' with robot {robot.name!r}"
    length = AUTHORS_STICK[0]
    under = length - STICK_GRIP - HAND_ROOM
    if robot.hand is None:
        lowest = lowest_top_grasp(robot)
        need = lowest + REACH_MARGIN
        t = AUTHORS_STICK[1]  # a point TCP on the top faces: the stick's at s/2 + gap + t
        size = max(AUTHORS_CUBE, _up5(need), _up5(2.0 * (need - TOOL_GAP - t)))
        if size > MAX_ARENA_CUBE + 1e-9:
            raise TaskSpecError(f"{label}: its TCP reaches no lower than {lowest:.2f} m pointing down, so "
                                f"the cube would have to be {size:.2f} m, more than the {MAX_ARENA_CUBE:.2f} m "
                                f"the cabinet takes")
        return ArenaLayout(size, length, t, True, t / 2.0, size / 2.0, under)
    from vkc_up.robots.hand_geometry import hand_extent

    ext = hand_extent(robot)
    forward = 0.0 if ext is None else max(0.0, ext.forward)
    size = t = min(AUTHORS_CUBE, hand_fit(robot))
    if size < MIN_ARENA_CUBE - 1e-9:
        raise TaskSpecError(f"{label}: its hand opens {robot.hand.width:.3f} m, so the cube and the stick it "
                            f"holds with {HAND_SPARE * 100:.0f} cm spare each side would be {max(size, 0.0):.3f} m, "
                            f"less than the {MIN_ARENA_CUBE:.2f} m the arena takes")
    stick_tcp = _raise(forward, t / 2.0)
    lowest = lowest_hand_tcp(robot, FLOOR_DISTANCE + size / 2.0)
    highest = size / 2.0 + _raise(forward, size / 2.0)
    if lowest > highest + 1e-9:
        raise TaskSpecError(
            f"{label}: a top grasp of the cube on the floor is out of its reach: pointing straight down at "
            f"{FLOOR_DISTANCE + size / 2.0:.2f} m or more from its base axis its TCP gets no lower than "
            f"{lowest:.3f} m (within its joint limits), and a top grasp of the {size:.2f} m cube (as wide as "
            f"its {robot.hand.width:.3f} m hand holds) needs it at {highest:.3f} m or lower")
    return ArenaLayout(size, length, t, True, stick_tcp, 0.0, under)


def hand_fit(robot: "RobotDescription") -> float:
    """The largest cube edge (m, in 5 mm steps) ``robot``'s hand holds with :data:`HAND_SPARE` each
    side of it (its opening less twice that; may be zero or less for a narrow hand)."""
    return math.floor(round((robot.hand.width - 2.0 * HAND_SPARE) / 0.005, 6)) * 0.005


def _raise(forward: float, half: float) -> float:
    """How far above the centre line of what it holds from above (``half`` its height) a hand whose
    fingers reach ``forward`` past the TCP grasps it: just enough for the open fingertips to clear
    the support by :data:`HAND_SPARE`, at most until they reach the centre (the grasp candidates'
    rule, :mod:`vkc_up.motion.grasp_candidates`)."""
    return min(forward, max(0.0, forward - half + HAND_SPARE))


@lru_cache(maxsize=16)
def lowest_hand_tcp(robot: "RobotDescription", distance: float) -> float:
    """The lowest TCP height (m) :func:`~vkc_up.robots.reach.lowest_top_tcp` finds for ``robot``
    pointing straight down (within :data:`STRAIGHT_DOWN`) ``distance`` or more from its base axis."""
    from vkc_up.robots.reach import lowest_top_tcp

    return lowest_top_tcp(robot, distance, STRAIGHT_DOWN)
