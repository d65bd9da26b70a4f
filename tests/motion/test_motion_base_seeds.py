"""Whole-body IK seeds for the mobile base: on the reach ring, outside the obstacles' footprints,
collision-free with their arm; an unreachable target fails at once with one short line."""

from __future__ import annotations

import math
import re
from dataclasses import replace

import numpy as np
import pytest

from vkc_up.kinematics import se3
from vkc_up.motion.actions import ActionRunner
from vkc_up.motion.budget import MotionBudget
from vkc_up.motion.base_seeds import BaseSeeder, make_seeder
from vkc_up.motion.ik import IKOptions, IKTarget, solve_ik
from vkc_up.motion.options import MotionOptions
from vkc_up.motion.rrt import RRTOptions
from vkc_up.motion.session import MotionSession
from vkc_up.robots.reach import base_ring, robot_reach
from vkc_up.scene import TaskSpec

TOP = [0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)]


def table_scene(cube_xy=(0.5, 0.0), table=(1.6, 1.0, 0.75)) -> TaskSpec:
    """One box table at the origin, a 6 cm cube on it, the robot 2.5 m away; no base poses."""
    return TaskSpec.from_dict({
        "name": "seeds",
        "robot": {"base": [2.5, 0.0, 3.0]},
        "objects": [{"name": "cube", "kind": "rigid", "model": "cube", "params": {"size": 0.06},
                     "grasp": {"link": "cube_cube_link", "xyz": [0, 0, 0.2], "quat": TOP}}],
        "places": [{"name": "top", "pose": {"xyz": [cube_xy[0], cube_xy[1], table[2] + 0.03]}}],
        "obstacles": [{"name": "table", "box": list(table), "pose": {"xyz": [0, 0, table[2] / 2]}}],
        "initial": {"cube": "top"},
        "goal": {"cube": "top"},
    })


def grasp_target(s, runner):
    xyz, quat = runner.context().grasp_target(s.object_spec("cube"))
    return IKTarget(s.vkc.tip_link, xyz, quat)


@pytest.mark.slow
def test_seeds_are_outside_footprints_on_the_ring_and_collision_free():
    with MotionSession(table_scene(cube_xy=(0.65, 0.0))) as s:
        runner = ActionRunner(s)
        seeder = BaseSeeder(s, s.robot_joints, grasp_target(s, runner))
        rng = np.random.default_rng(0)
        seeds = [q for q in (seeder(rng, {}) for _ in range(15)) if q is not None]
        assert len(seeds) >= 10
        for q in seeds:
            xy = np.array([q[n] for n in s.base_joints[:2]])
            assert seeder.outside_footprints(xy)
            assert not (abs(xy[0]) <= 0.8 + seeder.radius and abs(xy[1]) <= 0.5 + seeder.radius)
            assert seeder.r_lo - 1e-9 <= np.hypot(*(xy - seeder.target[:2])) <= seeder.r_hi + 1e-9
            s.world.set_q(s.body, q)
            assert not s.world.in_collision()
        assert seeder.stats.seeds == len(seeds)
        assert seeder.stats.rejected["base in an obstacle's footprint"] > 0


@pytest.mark.slow
def test_unreachable_target_fails_with_one_short_line_and_details():
    # the cube in the middle of a 3 x 3 m table: no base outside it comes within the arm's reach
    task = table_scene(cube_xy=(0.0, 0.0), table=(3.0, 3.0, 0.75))
    with MotionSession(task) as s:
        runner = ActionRunner(s, seed=0)
        seeder, why = make_seeder(s, s.robot_joints, grasp_target(s, runner), np.random.default_rng(0))
        assert why.startswith("no collision-free base pose reaches")
        assert seeder.stats.closest_m > seeder.stats.reach_m
        res = runner.execute("(pick-vkc cube top vkc)", evaluations=60_000, strict=False)
        assert not res.success
        assert "\n" not in res.reason and len(res.reason) < 250, res.reason
        assert "no collision-free base pose reaches" in res.reason and "closest" in res.reason
        assert res.time_s < 10.0 * 1.5
        assert res.times.ik_s is not None


@pytest.mark.slow
def test_failed_ik_reason_counts_causes_and_keeps_details():
    # reachable in principle, but one DLS iteration per seed cannot converge: the IK stops on its seed
    # count (five seeds; the evaluation budget is far off), and the reason counts the causes in one
    # bounded line
    opts = MotionOptions(ik=IKOptions(max_iters=1, restarts=4))
    with MotionSession(table_scene(cube_xy=(0.65, 0.0))) as s:
        runner = ActionRunner(s, opts, seed=0)
        ctx = runner.context()
        ik = ctx.ik_search(s.robot_joints, grasp_target(s, runner), ctx.start(), budget=100_000)
        goals, why = ik.goals, ik.reason
        assert goals == []
        assert re.fullmatch(r"no verified IK for link 'ur_arm_ee_link' after 5 seeds \(best error [\d.]+ mm, "
                            r"[\d.]+ rad; did not converge 5\)", why), why
        assert ik.ik.seeds == 5 and ik.ik.rejected == {"did not converge": 5}
        assert not ik.ik.budget_exhausted
        assert ik.seeding.seeds >= 1  # the seeds came from the base seeder
        assert len(ik.ik.contacts) <= 5
        assert all(c.depth_m <= 0 and c.candidates >= 1 for c in ik.ik.contacts)


@pytest.mark.slow
def test_pick_without_base_poses_succeeds():
    with MotionSession(table_scene(cube_xy=(0.65, 0.0))) as s:
        res = ActionRunner(s, seed=0).execute("(pick-vkc cube top vkc)", evaluations=360_000, strict=False)
        assert res.success, res.reason
        assert res.seeding.seeds >= 1


def box_tables_scene() -> TaskSpec:
    """Two turned box tables, the cube 0.18 m from the first one's long edge, no base poses."""
    yaw = 0.6
    local = (0.3, 0.5 - 0.18)  # on the 1.6 x 1.0 table, near its +y edge
    c, s_ = math.cos(yaw), math.sin(yaw)
    x, y = 1.0 + c * local[0] - s_ * local[1], -0.5 + s_ * local[0] + c * local[1]
    return TaskSpec.from_dict({
        "name": "box_tables",
        "robot": {"base": [-1.5, 1.5, 0.0]},
        "objects": [{"name": "cube", "kind": "rigid", "model": "cube", "params": {"size": 0.06},
                     "grasp": {"link": "cube_cube_link", "xyz": [0, 0, 0.2], "quat": TOP}}],
        "places": [{"name": "top", "pose": {"xyz": [x, y, 0.78], "yaw": 0.4}, "support": "table_0"}],
        "obstacles": [{"name": "table_0", "box": [1.6, 1.0, 0.75], "pose": {"xyz": [1.0, -0.5, 0.375], "yaw": yaw}},
                      {"name": "table_1", "box": [1.4, 1.1, 0.72], "pose": {"xyz": [-1.2, -1.6, 0.36], "yaw": -0.3}}],
        "initial": {"cube": "top"},
        "goal": {"cube": "top"},
    })


def fixed_counts() -> MotionOptions:
    """Fixed IK restarts and RRT checks under a wall budget no loaded machine reaches."""
    return replace(MotionOptions(), budget=MotionBudget(evaluations=1_800_000), ik=IKOptions(restarts=60),
                   rrt=RRTOptions(range=1.0, max_checks=20000))


@pytest.mark.slow
def test_pick_on_box_tables_without_base_poses_succeeds_with_the_base_outside_the_table():
    with MotionSession(box_tables_scene()) as s:
        res = ActionRunner(s, options=fixed_counts(), seed=0).execute("(pick-vkc cube top vkc)",
                                                                      strict=False)
        assert res.success, res.reason
        seeder = BaseSeeder(s, s.robot_joints, IKTarget(s.ee_link, (1.0, -0.5, 1.0), TOP))
        end = res.path[-1]
        xy = np.array([end[res.joint_names.index(n)] for n in s.base_joints[:2]])
        assert seeder.outside_footprints(xy)


@pytest.mark.slow
def test_target_beyond_the_top_down_reach_fails_before_any_ik_with_one_line():
    # the cube in the middle of a 1.6 x 0.8 table: 0.4 m from the long edges, so the base centre
    # stays at least 0.4 m + its radius away, beyond the arm's reach with a top-down grasp
    # (though within its reach at other orientations)
    task = table_scene(cube_xy=(0.0, 0.0), table=(1.6, 0.8, 0.75))
    with MotionSession(task) as s:
        res = ActionRunner(s, options=fixed_counts(), seed=0).execute("(pick-vkc cube top vkc)",
                                                                      strict=False)
        assert not res.success
        assert "\n" not in res.reason and len(res.reason) < 250, res.reason
        m = re.search(r"no collision-free base pose reaches \(.*\) within ([\d.]+) m: closest ([\d.]+) m",
                      res.reason)
        assert m, res.reason
        assert float(m.group(2)) > float(m.group(1))
        assert res.ik is None  # no IK seed was tried
        seeds = res.seeding
        assert seeds.closest_free_m > seeds.reach_m and seeds.seeds == 0


def test_push_out_and_exit_distance_follow_the_padded_footprint():
    with MotionSession(table_scene(cube_xy=(0.65, 0.0))) as s:
        seeder = BaseSeeder(s, s.robot_joints, IKTarget(s.ee_link, (0.65, 0.0, 1.0), TOP))
        edge = 0.8 + seeder.radius  # the padded footprint's +x side
        inside = np.array([edge - 0.1, 0.2])
        assert not seeder.outside_footprints(inside)
        out = seeder.push_out(inside)
        assert seeder.outside_footprints(out) and out[0] == pytest.approx(edge, abs=2e-3)
        assert out[1] == pytest.approx(0.2)
        far = np.array([3.0, 0.0])
        assert np.array_equal(seeder.push_out(far), far)
        x0 = seeder.target[0]
        assert seeder.exit_distance(0.0, 5.0) == pytest.approx(edge - x0, abs=2e-3)
        project = seeder.projection(s.robot_joints)
        q = np.zeros(len(s.robot_joints))
        q[s.robot_joints.index(s.base_joints[0])], q[s.robot_joints.index(s.base_joints[1])] = inside
        moved = project(q)
        assert moved[s.robot_joints.index(s.base_joints[0])] == pytest.approx(edge, abs=2e-3)


@pytest.mark.slow
def test_top_down_reach_bounds_what_the_arm_solves():
    # the reach with the approach is short of the reach at any orientation, the arm holds the
    # approach just inside it and no restart holds it well beyond
    with MotionSession(table_scene(cube_xy=(0.65, 0.0))) as s:
        runner = ActionRunner(s)
        target = grasp_target(s, runner)
        seeder = BaseSeeder(s, s.robot_joints, target)
        reach = seeder.r_hi
        model, tcp = robot_reach(s.robot).model, np.array(s.robot.tool.tcp, float)
        assert reach < base_ring(seeder.target, model)[1] - 0.1
        rot = se3.quat_to_matrix(target.orientation)

        def solves(r: float) -> bool:
            s.world.set_q(s.body, dict(zip(s.base_joints, (seeder.target[0] - r, seeder.target[1], 0.0))))
            ee = np.eye(4)
            ee[:3, :3], ee[:3, 3] = rot, seeder.target
            xyz, quat = se3.matrix_to_pose(ee @ se3.inverse(tcp))
            res = solve_ik(s.world, s.body, s.arm_joints, IKTarget(s.ee_link, xyz, quat),
                           rng=np.random.default_rng(0), options=IKOptions(restarts=60, check_collision=False))
            return res.success

        assert solves(reach - 0.1)
        assert not solves(reach + 0.05)



@pytest.mark.slow
def test_seeder_reach_follows_the_robot_file_the_task_names(tmp_path):
    # a user's robot file (a copy of the shipped panda), then the same file with its TCP 0.2 m
    # further out: the seeder's reach is the reach of the description the session plans with,
    # computed again for the edited file, not cached under the file's name
    import yaml

    from vkc_up.robots.description import robot_file

    data = yaml.safe_load(robot_file("panda").read_text())
    path = tmp_path / "my_panda.yaml"
    task = table_scene(cube_xy=(0.65, 0.0)).to_dict()
    task["robot"]["model"] = str(path)
    reaches = []
    for tcp_z in (0.1, 0.3):
        data["tool"]["xyz"] = [0.0, 0.0, tcp_z]
        path.write_text(yaml.safe_dump(data))
        with MotionSession(TaskSpec.from_dict(task)) as s:
            seeder = BaseSeeder(s, s.robot_joints, grasp_target(s, ActionRunner(s)))
            reaches.append((seeder.reach.max_reach, seeder.r_hi))
    (short_max, short_ring), (long_max, long_ring) = reaches
    assert long_max > short_max + 0.15  # the TCP swings 0.2 m further round the shoulder
    assert long_ring != pytest.approx(short_ring, abs=0.01)
