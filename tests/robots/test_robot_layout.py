"""Generated tables and pre-sampled base poses follow the task's robot (``vkc_up.robots.layout``)."""

import math
from functools import lru_cache

import numpy as np
import pytest

from vkc_up.scene.generators import get_task
from vkc_up.scene.generators import CUBE_SIZE, TABLE_HEIGHT
from vkc_up.errors import RobotError
from vkc_up.robots import load_robot
from vkc_up.robots.layout import STANDOFF_FRACTION, seed_radius, table_layout
from vkc_up.robots.reach import base_ring, reach_model


@lru_cache(maxsize=None)
def _pybullet_tcp_points(name: str, n: int = 8000, seed: int = 7) -> np.ndarray:
    """TCP positions of ``n`` random group configurations, the base at the origin, computed by
    PyBullet's forward kinematics on the robot's URDF (not by ``vkc_up.kinematics``): the reference
    the reach-derived layout values are checked against. Joint limits are PyBullet's reading of the
    URDF (a joint without limits: [-pi, pi])."""
    import pybullet as pb

    robot = load_robot(name)
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(robot.urdf), basePosition=[0, 0, robot.base.z], useFixedBase=True,
                           physicsClientId=cid)
        joints = {pb.getJointInfo(body, i, physicsClientId=cid)[1].decode(): i
                  for i in range(pb.getNumJoints(body, physicsClientId=cid))}
        links = {pb.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i for i in joints.values()}
        ee = links[robot.ee_link]
        rng = np.random.default_rng(seed)
        bounds = []
        for name in robot.group:
            lo, hi = pb.getJointInfo(body, joints[name], physicsClientId=cid)[8:10]
            bounds.append((lo, hi) if hi > lo else (-math.pi, math.pi))
        Q = np.column_stack([rng.uniform(lo, hi, n) for lo, hi in bounds])
        tcp = np.asarray(robot.tool.tcp)[:3, 3]
        out = np.empty((n, 3))
        for k, q in enumerate(Q):
            for name, v in zip(robot.group, q):
                pb.resetJointState(body, joints[name], v, physicsClientId=cid)
            pos, quat = pb.getLinkState(body, ee, computeForwardKinematics=True, physicsClientId=cid)[4:6]
            rot = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
            out[k] = np.array(pos) + rot @ tcp
        return out
    finally:
        pb.disconnect(cid)


def _reach_at(points: np.ndarray, z: float | None = None) -> float:
    """The largest horizontal TCP distance from the base axis, over the 10 cm height band (edges at
    multiples of 10 cm) holding ``z``, or over every height above the floor."""
    above = points[points[:, 2] >= 0]
    if z is not None:
        band = math.floor(z / 0.1)
        above = above[np.floor(above[:, 2] / 0.1) == band]
    return float(np.hypot(above[:, 0], above[:, 1]).max())


def _standoffs(task):
    return {round(math.hypot(p.pose.xyz[0] - p.base.x, p.pose.xyz[1] - p.base.y), 9) for p in task.places}


def test_the_husky_file_keeps_its_hand_tuned_tables():
    task = get_task("rearrange", objects=4, seed=0, robot="husky_ur5e")
    assert task.to_dict() == get_task("rearrange", objects=4, seed=0).to_dict()
    assert _standoffs(task) == {0.8} and {o.box[2] for o in task.obstacles} == {TABLE_HEIGHT}


def test_a_robot_without_layout_stands_at_a_fraction_of_its_reach():
    """The standoff is 0.7 of the arm's horizontal reach at the grasp height, the reach measured here
    with PyBullet's kinematics on other random samples (the two sampled maxima agree to a few mm)."""
    panda = load_robot("panda")
    assert not panda.layout
    task = get_task("rearrange", objects=4, seed=0, robot="panda")
    grasp_z = TABLE_HEIGHT + CUBE_SIZE / 2
    (standoff,) = _standoffs(task)
    assert standoff == pytest.approx(0.7 * _reach_at(_pybullet_tcp_points("panda"), grasp_z), abs=0.015)
    assert STANDOFF_FRACTION == 0.7
    _lo, r_max = base_ring((0, 0, grasp_z), reach_model(panda))
    assert standoff == round(STANDOFF_FRACTION * r_max, 9)  # one model: the generator used it as is
    assert _standoffs(task) != _standoffs(get_task("rearrange", objects=4, seed=0))


def test_layout_values_in_a_robot_file_win_and_a_low_reach_lowers_the_tables(tmp_path):
    src = load_robot("panda").source
    text = open(src).read()
    f = tmp_path / "panda_layout.yaml"
    f.write_text(text + "layout: {standoff: 0.7}\n")
    robot = load_robot(f)
    lay = table_layout(robot, TABLE_HEIGHT, CUBE_SIZE / 2)
    assert lay.standoff == 0.7 and lay.table_height == TABLE_HEIGHT
    reach = reach_model(robot)
    hi = reach.heights[1]
    lower = table_layout(robot, hi + 0.5, CUBE_SIZE / 2)  # a table above the TCP's reach comes down
    assert lower.table_height < hi and reach.band_of(lower.table_height + CUBE_SIZE / 2) is not None
    with pytest.raises(RobotError, match="no table top"):
        table_layout(robot, 1.0, hi + 1.0)  # the grasp point would be above every reachable height


def test_a_stated_layout_is_read_from_the_file_alone(tmp_path):
    """A generator whose robot states both values builds no robot model (the URDF here does not exist)."""
    from vkc_up.robots.layout import declared_layout

    f = tmp_path / "r.yaml"
    f.write_text("urdf: missing.urdf\ngroup: [j]\nee_link: e\nlayout: {table_height: 0.7, standoff: 0.6}\n")
    assert declared_layout("husky_ur5e") == {"table_height": 0.55, "standoff": 0.8, "seed_radius": 1.3}
    lay = table_layout(str(f), TABLE_HEIGHT, CUBE_SIZE / 2)
    assert (lay.table_height, lay.standoff) == (0.7, 0.6)
    f.write_text("urdf: missing.urdf\ngroup: [j]\nee_link: e\nlayout: {standoff: -1}\n")
    with pytest.raises(RobotError, match="layout.standoff: must be > 0"):
        table_layout(str(f), TABLE_HEIGHT, CUBE_SIZE / 2)


def test_the_ik_seed_radius_is_the_husky_files_or_the_reach_plus_the_tcp_offset(tmp_path):
    assert seed_radius(load_robot("husky_ur5e")) == 1.3 == seed_radius(load_robot("husky_ur5e_box"))
    tool_offsets = {"panda": 0.105, "kuka_iiwa": 0.095}  # the robot files' tool xyz: on the z axis
    for name, offset in tool_offsets.items():
        robot = load_robot(name)
        want = _reach_at(_pybullet_tcp_points(name)) + offset  # PyBullet's FK, other samples
        assert seed_radius(robot) == pytest.approx(want, abs=0.015)
        assert 0.9 < seed_radius(robot) < 1.3  # these arms reach less far than the UR5e on the Husky
    f = tmp_path / "panda_seed.yaml"
    f.write_text(open(load_robot("panda").source).read() + "layout: {seed_radius: 0.9}\n")
    assert seed_radius(load_robot(f)) == 0.9


def test_the_runner_seeds_the_base_within_the_task_robots_radius():
    from dataclasses import replace

    from vkc_up.motion.actions import ActionRunner
    from vkc_up.motion.session import MotionSession
    from vkc_up.pipeline.robot_swap import with_robot

    with MotionSession(with_robot(get_task("rearrange", objects=1, seed=0), "panda")) as s:
        runner = ActionRunner(s)
        bx, by, byaw = s.base_joints
        box = runner.context().base_seed_bounds((1.0, 2.0, 0.6))
        r = seed_radius(s.robot)
        assert box[bx] == pytest.approx((1.0 - r, 1.0 + r)) and box[by] == pytest.approx((2.0 - r, 2.0 + r))
        assert box[byaw] == pytest.approx((-math.pi, math.pi))
        runner.options = replace(runner.options, base_seed_radius=0.5)  # an explicit radius wins
        assert runner.context().base_seed_bounds((1.0, 2.0, 0.6))[bx] == pytest.approx((0.5, 1.5))


def _cube_sizes(task) -> set:
    return {o.params["size"] for o in task.objects}


def _panda_opening(tmp_path, width: float, name: str):
    """The shipped panda's file with its hand said to open ``width`` m."""
    import yaml

    from vkc_up.robots.description import robot_file

    data = yaml.safe_load(robot_file("panda").read_text())
    data["hand"]["width"], data["name"] = width, name
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_the_rearrangement_cubes_fit_the_hand(tmp_path):
    from vkc_up.errors import TaskSpecError

    assert _cube_sizes(get_task("rearrange", objects=2, robot="panda")) == {CUBE_SIZE}  # 8 cm: 6 cm cubes
    assert _cube_sizes(get_task("rearrange", objects=2, robot="kuka_iiwa")) == {CUBE_SIZE}  # no hand
    task = get_task("rearrange", objects=2, robot=_panda_opening(tmp_path, 0.052, "pads_panda"))  # the PR2's
    assert [round(s, 6) for s in _cube_sizes(task)] == [0.03]  # 1 cm spare each side
    assert all(p.pose.xyz[2] == pytest.approx(TABLE_HEIGHT + 0.015) for p in task.places)
    with pytest.raises(TaskSpecError, match=r"task 'rearrange' with robot 'tiny_panda': its hand opens 0\.040 m, "
                                            r"too little for a 0\.03 m cube with 1 cm spare each side"):
        get_task("rearrange", objects=2, robot=_panda_opening(tmp_path, 0.04, "tiny_panda"))
