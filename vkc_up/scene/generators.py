"""Task generators: the paper's experiments as :class:`~vkc_up.scene.TaskSpec` objects.

- :func:`rearrange` — Experiment 1 (Section V-A): ``m`` objects on ``m + 1`` tables, one object per table,
  random initial and goal assignments and a random robot start;
- :func:`drawer` — Experiment 2, symbolic part: open a drawer (the authors' benchmark env 2 geometry);
- :func:`door` — open a hinged door in a wall (the authors' benchmark env 1 geometry);
- :func:`arena` — Experiment 3: grasp the stick, fetch the cube from under the table with it, move the
  cube out, put the stick down, open the cabinet, put the cube inside, close the cabinet (the authors'
  ten-action ``place_ball_to_cabinet`` story; geometry of their ``arena_env``).

They build scenes, and ``rearrange`` lays its tables out from the robot's reach, ``arena`` its cube,
stick and grasps from the robot's hand and reach (:mod:`vkc_up.robots.layout`), so they live on the
scene side: the encodings (:mod:`vkc_up.domains`)
take the spec they return and know nothing of robots or geometry.

Geometry (poses, grasps, joint values, obstacles) comes from the authors' benchmark scenes, with their (w, x, y, z) quaternions converted to our (x, y, z, w) and their
inverted-chain joint objectives converted to the objects' own URDF convention (cabinet door opened =
-1.5 rad, drawer opened = +0.6 m, door opened = +1.5 rad). Base poses for the conventional encoding are
pre-sampled by hand where the authors give none; they are approximate stand-off poses and the motion
side may re-sample them. Models, link and joint names, grasps and joint values agree with
:mod:`vkc_up.kinematics.models` (``object_model(spec.model, spec.name, **spec.params)`` builds each
object; ``tests/domains/test_dom_models.py`` checks the agreement).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vkc_up.errors import TaskSpecError, brief
from vkc_up.scene.spec import (
    BasePose,
    Grasp,
    JointState,
    ObjectSpec,
    Obstacle,
    Place,
    Pose,
    RobotSpec,
    MAX_OBJECTS,
    TaskSpec,
    load_task,
    yaw_quat,
)

#: The task names :func:`get_task` knows (besides a path to a YAML file).
TASKS = ("rearrange", "drawer", "door", "arena")

#: A top-down grasp 0.2 m above a small object's root link: the end-effector x axis points down
#: (authors' 2021 marker attach offset, (w,x,y,z) = (0.7071, 0, 0.7071, 0)).
TOP_GRASP = Pose((0.0, 0.0, 0.2), (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)))

#: Rearrangement tables: 0.5 m square boxes, by default 0.55 m high. Their height and the base pose's
#: standoff in front of each come from the task's robot (:func:`vkc_up.robots.layout.table_layout`):
#: the Husky's file gives 0.55 m and 0.8 m (its UR5e reaches the table centre, its 0.5 m collision
#: cylinder then clears the table by 5 cm); other robots' follow from their reach.
TABLE_HEIGHT = 0.55
TABLE_SIZE = 0.5
CUBE_SIZE = 0.06
#: The robot a generated task is laid out for when none is named (the spec's default robot).
DEFAULT_ROBOT = "husky_ur5e"


def _wxyz(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """Convert an Eigen (w, x, y, z) quaternion to our (x, y, z, w), normalised."""
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return (x / n, y / n, z / n, w / n)


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> Pose:
    return Pose((float(x), float(y), float(z)), yaw_quat(yaw))


def _check_seed(seed, task: str) -> int:
    """``numpy.random.default_rng`` takes whole numbers >= 0 only."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise TaskSpecError(f"{task}: the seed must be a whole number >= 0, got {brief(seed)}")
    return int(seed)


def rearrange(m: int, seed: int = 0, robot: str | None = None) -> TaskSpec:
    """Experiment 1: re-arrange ``m`` objects on ``m + 1`` tables, one object per table.

    Tables ``table_1 .. table_{m+1}`` stand on a ring of radius ``R = max(2, 1.6 (m+1) / 2 pi)`` m
    (about 1.6 m apart; 0.5 m square, for the Husky 0.55 m high); objects ``ball_1 .. ball_m`` are
    6 cm cubes (smaller for a hand that opens less, :func:`_rearrange_cube`) on the table tops (free yaw). Each table has one pre-sampled robot base pose in front
    of it (conventional encoding), for the Husky 0.8 m from its centre. Table height and standoff
    follow ``robot`` (:data:`DEFAULT_ROBOT` if None; the spec still names the default robot, which
    :func:`vkc_up.pipeline.robot_swap.with_robot` replaces). Randomness, all from ``numpy.random.default_rng(seed)`` in this order: the
    initial tables (a random permutation), the goal tables (another), the robot start (uniform in the
    disc of radius ``R - 1.4`` m inside the ring, uniform yaw).

    Args:
        m: number of objects, >= 1.
        seed: random seed.
        robot: the robot (shipped name or robot file) the tables and base poses are laid out for.

    Raises:
        TaskSpecError: if ``m < 1`` or ``m >`` :data:`~vkc_up.scene.spec.MAX_OBJECTS`, or ``seed`` is not a
            whole number >= 0.
        RobotError: ``robot`` is not a valid robot, or reaches no table height.
    """
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 1 <= m <= MAX_OBJECTS:
        raise TaskSpecError(f"rearrange: the number of objects must be a whole number in 1..{MAX_OBJECTS}, "
                            f"got {brief(m)}")
    m = int(m)
    rng = np.random.default_rng(_check_seed(seed, "rearrange"))
    size = _rearrange_cube(robot)
    layout = _table_layout(robot, size)
    height, standoff = layout.table_height, layout.standoff
    n = m + 1
    radius = max(2.0, 1.6 * n / (2.0 * math.pi))
    places, obstacles = [], []
    for i in range(n):
        theta = 2.0 * math.pi * i / n
        cx, cy = radius * math.cos(theta), radius * math.sin(theta)
        name = f"table_{i + 1}"
        obstacles.append(Obstacle(name, _pose(cx, cy, height / 2.0, theta),
                                  box=(TABLE_SIZE, TABLE_SIZE, height)))
        bx, by = (radius - standoff) * math.cos(theta), (radius - standoff) * math.sin(theta)
        places.append(Place(name, _pose(cx, cy, height + size / 2.0, theta), free_axes=("yaw",),
                            base=BasePose(bx, by, theta), support=name))
    initial_tables = rng.permutation(n)[:m]
    goal_tables = rng.permutation(n)[:m]
    r = math.sqrt(rng.uniform()) * (radius - 1.4)
    phi = rng.uniform(-math.pi, math.pi)
    yaw = rng.uniform(-math.pi, math.pi)
    objects = tuple(
        ObjectSpec(f"ball_{k + 1}", "rigid", model="cube", params={"size": size},
                   grasp=Grasp(f"ball_{k + 1}_cube_link", TOP_GRASP))
        for k in range(m))
    return TaskSpec(
        name=f"rearrange_m{m}_s{seed}",
        description=f"re-arrange {m} objects on {n} tables, one object per table (seed {seed})",
        robot=RobotSpec(base=BasePose(r * math.cos(phi), r * math.sin(phi), yaw)),
        objects=objects,
        places=tuple(places),
        obstacles=tuple(obstacles),
        initial={f"ball_{k + 1}": f"table_{int(initial_tables[k]) + 1}" for k in range(m)},
        goal={f"ball_{k + 1}": f"table_{int(goal_tables[k]) + 1}" for k in range(m)},
    )


def _table_layout(robot: str | None, size: float):
    """The rearrangement tables' layout for ``robot``: the grasp point is the cube's centre."""
    from vkc_up.robots.layout import table_layout

    return table_layout(robot or DEFAULT_ROBOT, TABLE_HEIGHT, size / 2.0)


def _rearrange_cube(robot: str | None) -> float:
    """The rearrangement cubes' edge for ``robot``: :data:`CUBE_SIZE`, or for a robot whose hand
    opens less, the largest cube it holds with :data:`~vkc_up.robots.layout.HAND_SPARE` each side (the arena's rule,
    :func:`vkc_up.robots.layout.hand_fit`: the PR2's fingers, open 5.2 cm, hold a 3 cm cube).

    Raises:
        TaskSpecError: the hand holds no cube of :data:`~vkc_up.robots.layout.MIN_ARENA_CUBE`.
    """
    described = _layout_robot(robot)
    if described is None or described.hand is None:
        return CUBE_SIZE
    from vkc_up.robots.layout import HAND_SPARE, MIN_ARENA_CUBE, hand_fit

    fit = hand_fit(described)
    if fit < MIN_ARENA_CUBE - 1e-9:
        raise TaskSpecError(f"task 'rearrange' with robot {described.name!r}: its hand opens "
                            f"{described.hand.width:.3f} m, too little for a {MIN_ARENA_CUBE:.2f} m cube "
                            f"with {HAND_SPARE * 100:.0f} cm spare each side")
    return min(CUBE_SIZE, fit)


def drawer() -> TaskSpec:
    """Experiment 2 (symbolic part): open ``drawer0`` (the authors' benchmark env 2).

    ``drawer0`` sits at (4, 2.5, 0.9) facing yaw pi on ``table1``; prismatic joint
    ``drawer0_base_drawer_joint``, closed 0 m, opened 0.6 m (the authors' baseline target). The robot
    starts in the 1.25 m corridor between ``table0`` and ``table1``; the conventional base poses stand
    sideways in it, 0.85 m south of the handle.
    """
    d = ObjectSpec(
        "drawer0", "articulated", model="drawer",
        # the authors' (w,x,y,z) (0.5, 0.5, -0.5, -0.5) turned for our x-approach end effector (R Ry(-pi/2))
        grasp=Grasp("drawer0_handle_link", Pose((0.2, 0.0, 0.0), (0.0, -math.sqrt(0.5), -math.sqrt(0.5), 0.0))),
        joint="drawer0_base_drawer_joint", pose=_pose(4.0, 2.5, 0.9, math.pi),
        states=(JointState("closed", 0.0, base=BasePose(3.0, 1.65, math.pi / 2)),
                JointState("opened", 0.6, opens=True, base=BasePose(2.85, 1.65, math.pi / 2))))
    return TaskSpec(
        name="drawer",
        description="open the drawer (authors' benchmark env 2)",
        robot=RobotSpec(base=BasePose(2.9, -0.5, math.pi / 2.0)),
        objects=(d,),
        places=(),
        obstacles=(Obstacle("table0", _pose(1.125, 2.5, 0.35), box=(2.25, 3.25, 0.7)),
                   Obstacle("table1", _pose(4.0, 2.5, 0.35), box=(1.0, 6.0, 0.7)),
                   Obstacle("table2", _pose(2.25, 6.0, 0.35), box=(4.5, 1.0, 0.7))),
        initial={"drawer0": "closed"},
        goal={"drawer0": "opened"},
    )


def door() -> TaskSpec:
    """Open the hinged ``door_north`` (width 1.1 m, right-handed) in the north wall of a room (the
    authors' benchmark env 1, simplified to four walls around a 1.1 m gap; the door model is built
    with ``wall_length=0`` since the walls are obstacles here). Revolute joint ``door_north_door_joint``,
    closed 0, opened 1.5 rad (pushed open, away from the room).

    **Departure: the robot's base collides as a box, not the authors' cylinder**
    (``robot.params = {"collision": "box"}``, :func:`vkc_up.kinematics.models.husky_ur5e`: body +
    wheel envelope 0.9874 x 0.6851 m instead of the r 0.5 m cylinder). Pushing the door to 1.5 rad
    takes the base into the 1.1 m doorway while the hand stays on the handle, which is 0.08 m from
    the free edge (the end effector 0.2 m behind it, turning with the pane). Measured with
    whole-body IK (collision-free, base centre at x <= 5.0): with the cylinder the centre must sit
    at y in [0.5, 0.6] (a 10 cm window, touching both sides of the opening; it fits at 1.0-1.2 rad
    only by grazing the wall), with the box aligned with the opening at y in [0.34, 0.76] (42 cm)
    and, early in the swing, close to the wall end where the pane leaves most room. A 10 cm window
    leaves the closed-chain continuation almost no way through the doorway, so it stalls early in the
    swing with the cylinder. Every other task has room to spare and keeps the authors' cylinder.

    Pre-sampled base poses (conventional encoding; the VKC look-ahead also uses them as IK seeds):
    closed (4.2, 0.4, 0) in front of the handle, opened (5.35, 0.4, 0) in the doorway, aligned with
    it (a diagonal yaw there puts the box into the wall). ``wall_north_right`` starts 6 mm
    beyond the door post (more than the 5 mm closure tolerance) instead of running through it.
    """
    h = 2.06
    d = ObjectSpec(
        "door_north", "articulated", model="door", params={"width": 1.1, "side": "right", "wall_length": 0.0},
        grasp=Grasp("door_north_handle_link", Pose((-0.2, 0.05, 0.0), (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)))),
        joint="door_north_door_joint", pose=_pose(5.0, 0.55, 0.0),
        states=(JointState("closed", 0.0, base=BasePose(4.2, 0.4, 0.0)),
                JointState("opened", 1.5, opens=True, base=BasePose(5.35, 0.4, 0.0))))
    walls = (
        Obstacle("wall_north_left", _pose(5.0, -1.5, h / 2), box=(0.1, 3.0, h)),
        # from the door post's outer face (y = 1.25) plus 6 mm: the post is the closed chain's
        # tip, which may stray by the 5 mm closure tolerance; a wall through the post made the
        # penetration depth Bullet reports jump with sub-millimetre closure errors
        Obstacle("wall_north_right", _pose(5.0, 2.128, h / 2), box=(0.1, 1.744, h)),
        Obstacle("wall_west", _pose(2.5, -3.0, h / 2), box=(5.1, 0.1, h)),
        Obstacle("wall_east", _pose(2.5, 3.0, h / 2), box=(5.1, 0.1, h)),
        Obstacle("wall_south", _pose(0.0, 0.0, h / 2), box=(0.1, 6.1, h)),
    )
    return TaskSpec(
        name="door",
        description="open the door in the north wall (authors' benchmark env 1, simplified)",
        robot=RobotSpec(base=BasePose(2.0, 0.5, 0.0), params={"collision": "box"}),
        objects=(d,),
        places=(),
        obstacles=walls,
        initial={"door_north": "closed"},
        goal={"door_north": "opened"},
    )


def arena(seed: int | None = None, robot: str | None = None, layout=None) -> TaskSpec:
    """Experiment 3: the tool-use task of the authors' ``arena_env``.

    ``marker0`` (a cube) lies under ``table0`` at ``loc_under_table0`` (the authors call this
    place ``loc_under_table1``), reachable only through the stick; ``stick0`` (a tool) lies on
    ``table1`` at ``loc_on_table1`` (the authors' ``loc_on_table0``); ``cabinet0`` (revolute door joint
    ``cabinet0_cabinet_door_joint``, closed 0, opened -1.5 rad) contains ``loc_cabinet_room`` (its front faces +y at y = -1.9; the door
    hinge is at x = 0.8, so the handle is near (-0.7, -1.9) closed and (0.7, -0.4) opened). The goal:
    the cube inside the closed cabinet and the stick back on its table. The authors' plan is ten
    pick/place actions.

    For the Husky (``robot`` None or :data:`DEFAULT_ROBOT`) the sizes and grasps are the authors'
    (a 0.2 m cube 1.3 m under the table, a 0.5 x 0.1 m stick held along its length); for another
    robot they come from :func:`vkc_up.robots.layout.arena_layout` (the cube and stick as wide as its
    hand holds, both grasped from above, the cube just under the table's edge), or the task is
    refused there with the reason. The spec still names the default robot, whose tool frame the
    grasps are written in (:func:`vkc_up.pipeline.robot_swap.with_robot` carries them over).

    Args:
        seed: ``None`` starts the robot at the origin (as the authors' node does); an integer draws a
            start pose from ``default_rng(seed)`` in the open area x in [-1.5, 1.5], y in [-0.5, 1.5].
        robot: the robot (shipped name or robot file) the arena is laid out for.
        layout: an :class:`~vkc_up.robots.layout.ArenaLayout` to use instead of ``robot``'s.

    Raises:
        TaskSpecError: a bad seed, or ``robot`` cannot do the task (the reason).
        RobotError: ``robot`` is not a valid robot.
    """
    if seed is None:
        start = BasePose(0.0, 0.0, 0.0)
    else:
        rng = np.random.default_rng(_check_seed(seed, "arena"))
        start = BasePose(float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-0.5, 1.5)),
                         float(rng.uniform(-math.pi, math.pi)))
    described = _layout_robot(robot)
    if layout is None:
        from vkc_up.robots.layout import ArenaLayout, arena_layout

        layout = ArenaLayout() if described is None else arena_layout(described)
    marker, stick, under, on_table1 = _arena_tools(layout, described)
    s = layout.cube_size
    cabinet = ObjectSpec(
        "cabinet0", "articulated", model="cabinet", params={"height": 1.9, "width": 0.8, "depth": 1.6},
        grasp=Grasp("cabinet0_handle_link", Pose((-0.2, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))),
        joint="cabinet0_cabinet_door_joint", pose=_pose(0.0, -2.3, 0.0, -1.57),
        states=(JointState("closed", 0.0, base=BasePose(-0.7, -1.1, -math.pi / 2)),
                JointState("opened", -1.5, opens=True, base=BasePose(-0.1, -0.5, 0.0))),
        contains=("loc_cabinet_room",))
    places = (
        under,
        Place("loc_on_ground", Pose((-1.0, 1.5, s / 2.0), _wxyz(0.0, 0.0, 0.0, 1.0)), free_axes=("yaw",),
              on_floor=True, accepts=("marker0",), base=BasePose(-1.0, 0.7, math.pi / 2)),
        # The authors put the cube at y = -2.0, but their marker had no collision geometry: with a real 0.2 m cube that puts its face on the closed door's plane (y = -1.9)
        # and the door cannot close. 5 cm further in leaves the door room to shut; the cube stands
        # 1 cm over the second shelf (its top at 0.99 m).
        Place("loc_cabinet_room", Pose((0.0, -1.95 - s / 2.0, 1.0 + s / 2.0), _wxyz(0.5, -0.5, 0.5, 0.5)),
              accepts=("marker0",), base=BasePose(0.0, -1.1, -math.pi / 2), support="cabinet0"),
        on_table1,
    )
    obstacles = (
        Obstacle("table0", _pose(-0.5, 3.5, 0.0), model="table",
                 params={"height": 0.8, "width": 3.0, "depth": 1.6}),
        Obstacle("table1", _pose(2.5, 1.0, 0.0), model="table",
                 params={"height": STICK_TABLE, "width": 1.0, "depth": 2.0}),
    )
    return TaskSpec(
        name="arena" if seed is None else f"arena_s{seed}",
        description="fetch the cube from under the table with the stick and put it in the cabinet",
        robot=RobotSpec(base=start),
        objects=(marker, stick, cabinet),
        places=places,
        obstacles=obstacles,
        initial={"marker0": "loc_under_table0", "stick0": "loc_on_table1", "cabinet0": "closed"},
        goal={"marker0": "loc_cabinet_room", "stick0": "loc_on_table1", "cabinet0": "closed"},
    )


#: The top of the table the stick lies on (m); the front edge of ``table0``, the cube's table (y, m).
STICK_TABLE = 0.72
TABLE0_EDGE = 2.7
#: Where the stick lies on ``table1``: its base link (the stick's near end; it extends towards -x).
STICK_XY = (2.5, 1.0)


def _layout_robot(robot: str | None):
    """The robot a generated task is laid out for (None: the default robot, the authors' layouts)."""
    if robot is None or robot == DEFAULT_ROBOT:
        return None
    from vkc_up.robots.description import task_robot

    return task_robot(str(robot))


def _top_frame(x: float, y: float, z: float) -> np.ndarray:
    """A canonical tool frame (x approach, y closing) at (x, y, z): approach straight down the
    link's -z, closing along its x."""
    return np.array([[0.0, 1.0, 0.0, x], [0.0, 0.0, -1.0, y], [-1.0, 0.0, 0.0, z], [0.0, 0.0, 0.0, 1.0]])


def _as_pose(T: np.ndarray) -> Pose:
    from vkc_up.kinematics import se3

    xyz, quat = se3.matrix_to_pose(T)
    return Pose(tuple(map(float, xyz)), tuple(map(float, quat)))


def _arena_tools(layout, robot) -> tuple[ObjectSpec, ObjectSpec, Place, Place]:
    """The cube, the stick, the cube's place under ``table0`` and the stick's on ``table1``.

    The cube's one grasp is both the stick's pose over it (when the stick fetches it) and, for a robot
    without a hand (whose pick of the cube takes the task's grasp as it is), the end effector's. So
    for such a robot the stick is held with the end effector's own axes, its length along the axis
    neither approach nor closing, and lies on ``table1`` as it will lie over the cube; a robot with a
    hand grasps the cube by its grasp candidates, and the stick lies flat throughout. Hand grasps are
    written for the default robot's tool frame (:func:`~vkc_up.pipeline.robot_swap.with_robot`
    carries them to the robot's)."""
    s, L, t = layout.cube_size, layout.stick_length, layout.stick_thickness
    cube_y = TABLE0_EDGE + layout.under
    if not layout.top_grasps:  # the authors'
        cube_grasp = Pose((0.0, 0.0, 0.2), _wxyz(0.7071, 0.0, 0.7071, 0.0))
        cube_yaw = 1.57
        stick_grasp = Pose((0.0, -0.6, 0.0), _wxyz(0.6533, -0.2706, -0.2706, 0.6533))
        on_table, base_y = Pose((*STICK_XY, 0.8), _wxyz(0.7071, 0.0, 0.0, -0.7071)), 2.1
        params = {"length": L}
    else:
        from vkc_up.kinematics import se3
        from vkc_up.robots.description import task_robot
        from vkc_up.robots.layout import STICK_GRIP

        default = task_robot(DEFAULT_ROBOT).tool
        grip = -(L - STICK_GRIP)  # the TCP's place along the stick (its axis is the link's -y)
        if robot.hand is not None:
            R_stick = np.eye(3)  # over the cube as on its table: flat
            cube_T_stick = se3.pose_to_matrix((0.0, 0.0, layout.stick_over_cube), (0.0, 0.0, 0.0, 1.0))
            stick_grasp = _as_pose(default.ee_grasp(_top_frame(0.0, grip, layout.stick_tcp)))
        else:
            tool = robot.tool
            tcp_length = float(np.linalg.norm(tool.tcp[:3, 3]))
            tcp_z = max(s / 2.0, layout.stick_over_cube - tcp_length)
            cube_T_stick = tool.ee_grasp(_top_frame(0.0, 0.0, tcp_z))  # the robot's own end effector
            R_stick = cube_T_stick[:3, :3]
            # the end effector on the stick's centre line with the stick's axes, grip from the far end
            up = -(tool.tcp[:3, :3] @ np.asarray(tool.approach, float))
            stick_T_ee = np.eye(4)
            stick_T_ee[:3, 3] = np.array([0.0, grip, 0.0]) + up * layout.stick_tcp - tool.tcp[:3, 3]
            stick_grasp = _as_pose(default.ee_grasp(tool.tool_pose(stick_T_ee)))
        cube_grasp = _as_pose(cube_T_stick)
        v = R_stick @ np.array([0.0, 1.0, 0.0])  # the stick's axis in the cube's frame (and in table1's)
        # the cube turned so the stick over it points out from under the table (-y), to the hand
        cube_yaw = -math.pi / 2 - math.atan2(-v[1], -v[0])
        R_place = se3.planar(0.0, 0.0, -math.atan2(v[1], v[0]))[:3, :3] @ R_stick
        z0 = STICK_TABLE + t / 2.0 - float(R_place[2, 2]) * t / 2.0
        T_place = np.eye(4)
        T_place[:3, :3], T_place[:3, 3] = R_place, (*STICK_XY, z0)
        on_table = _as_pose(T_place)
        base_y = cube_y + grip - 0.5  # the conventional pre-sampled base, 0.5 m behind the grip
        params = {"length": L, "thickness": t}
    marker = ObjectSpec("marker0", "rigid", model="cube", params={"size": s},
                        grasp=Grasp("marker0_cube_link", cube_grasp))
    stick = ObjectSpec("stick0", "tool", model="stick", params=params,
                       grasp=Grasp("stick0_stick_link", stick_grasp))
    under = Place("loc_under_table0", _pose(-1.0, cube_y, s / 2.0, cube_yaw), free_axes=("yaw",), tool_only=True,
                  on_floor=True, accepts=("marker0",), base=BasePose(-1.0, base_y, math.pi / 2), support=None)
    table = Place("loc_on_table1", on_table, accepts=("stick0",), base=BasePose(1.0, 1.0, 0.0), support="table1")
    return marker, stick, under, table


def get_task(name: str | Path, objects: int | None = None, seed: int = 0, robot: str | None = None) -> TaskSpec:
    """A task by name (``rearrange``, ``drawer``, ``door``, ``arena``) or from a YAML file.

    Args:
        name: a task name or a path ending in ``.yaml`` / ``.yml``.
        objects: number of objects (``rearrange`` only; default 8).
        seed: random seed (``rearrange``; ``arena`` uses it for the robot start when given explicitly
            through :func:`arena`).
        robot: the robot a generated task is laid out for (``rearrange``'s tables and base poses,
            the ``arena``'s cube, stick and grasps; the drawer and door scenes are the authors' and
            keep their Husky base poses, which the motion side re-samples); ignored for YAML files,
            which give their own.

    Raises:
        TaskSpecError: unknown task name, an object count given to a task that takes none, a bad count,
            a bad YAML file, or an arena that does not fit ``robot`` (the reason).
    """
    text = str(name)
    if text.endswith((".yaml", ".yml")) or isinstance(name, Path):
        if objects is not None:
            raise TaskSpecError(f"task file {text}: --objects applies to generated tasks only")
        return load_task(text)
    if text == "rearrange":
        return rearrange(8 if objects is None else objects, seed=seed, robot=robot)
    if text in ("drawer", "door", "arena"):
        if objects is not None:
            raise TaskSpecError(f"task {text} has a fixed set of objects; --objects applies to rearrange")
        if text == "arena":
            return arena(robot=robot)
        return {"drawer": drawer, "door": door}[text]()
    raise TaskSpecError(f"unknown task {text!r}; expected one of {', '.join(TASKS)} or a .yaml file")
