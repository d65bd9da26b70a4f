"""The whole pipeline (vkc_up.pipeline): the arena tool-use task and the drawer end to end with real
planners, timing, replay and rendering at a small size (the drawer through the conventional encoding
and the trajopt back-end runs from the command line, ``tests/commands/test_cmd_demo_readme.py``);
every bad-input path raises before any motion planning and writes nothing.

Motion budgets are generous: a seeded run succeeds on its first attempt on an idle machine, and the
budgets leave room for a loaded one, so the outcome does not depend on the machine's speed."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

import vkc_up
from vkc_up.scene.generators import drawer
from vkc_up.errors import MotionError, PlanningError, TaskSpecError, TimingError, VkcError
from vkc_up.motion.budget import MotionBudget
from vkc_up.pipeline import MotionStage, PipelineOptions, check_output_dir, prepare, run_task, state_error

SMALL = dict(width=96, height=72, max_frames_per_action=3, hold_frames=1)
BUDGET = 180_000  # evaluations per attempt of an action; seeded runs here need a fraction of it


@pytest.fixture(scope="module")
def drawer_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("drawer")
    return run_task("drawer", seed=0, out=out, evaluations=BUDGET, **SMALL), out


@pytest.mark.slow
def test_drawer_end_to_end(drawer_run):
    run, out = drawer_run
    assert run.success, run.reason
    assert [a.status for a in run.actions] == ["ok", "ok"]
    assert [a.kind for a in run.actions] == ["pick", "place-articulated"]
    for a in run.actions:
        assert a.verified and a.duration_s > 0 and a.replay_states > 0 and a.replay_collisions == 0
        assert a.sync_error < 1e-3 and a.n_waypoints >= 2
    assert [a.closed_chain_checked for a in run.actions] == [False, True]  # the drawer stays put
    # the drawer ends opened in the execution world: its joint trajectory reaches the goal (0.6 m);
    # a staged place ends with the release and retreat, on chains without the drawer
    seg = [g for g in run.segments if "drawer0_base_drawer_joint" in g.trajectory.joint_names][-1]
    col = list(seg.trajectory.joint_names).index("drawer0_base_drawer_joint")
    assert abs(abs(seg.trajectory.q[-1, col]) - 0.6) < 0.05
    assert abs(run.trajectory_duration_s - sum(a.duration_s for a in run.actions)) < 1e-9


@pytest.mark.slow
def test_drawer_outputs(drawer_run):
    from vkc_up.timing import read_trajectory

    run, out = drawer_run
    names = sorted(p.name for p in out.iterdir())
    assert names == ["demo.gif", "plan.json", "recording.npz", "summary.json", "trajectory.csv",
                     "trajectory.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["n_succeeded"] == 2
    assert summary["actions"][1]["action"] == "(place-vkc drawer0 drawer0_opened vkc)"
    assert summary["base_cost"] > 0 and summary["times_s"]["total"] > 0
    plan = json.loads((out / "plan.json").read_text())
    assert plan["status"] == "solved" and plan["plan"] == [a.action for a in run.actions]
    segs, doc = read_trajectory(out / "trajectory.json")
    assert doc["metadata"]["task"] == "drawer"
    # one segment per stage, in the plan's order; the opening stage holds the drawer
    assert [action for action, _ in itertools.groupby(s.action for s in segs)] == plan["plan"]
    assert [s for s in segs if s.action == plan["plan"][1]][0].attached == ("drawer0",)
    import imageio.v2 as imageio

    frames = imageio.mimread(out / "demo.gif")
    assert len(frames) >= 4 and frames[0].shape[:2] == (72, 96)
    assert len({f.tobytes() for f in frames}) >= 3  # the scene moves


@pytest.mark.slow
def test_drawer_recording(drawer_run):
    """The recording follows the run: its actions, the robot moving in each, the drawer only while
    it is held (it opens in the second action), the timeline as long as the timed motion."""
    from vkc_up.viz.recording import read_recording

    run, out = drawer_run
    rec = read_recording(out / "recording.npz")
    assert rec.success and [(a.action, a.status) for a in rec.actions] == [(a.action, "ok") for a in run.actions]
    # each segment (a stage of an action) is recorded on the 20 Hz grid: up to a sample per segment
    assert rec.duration == pytest.approx(run.trajectory_duration_s, abs=(len(run.segments) + 1) / 20.0)
    robot, drawer = rec.owner_mask("robot"), rec.owner_mask("drawer0")

    def moved(mask, index):
        rows = np.flatnonzero(rec.action == index)
        p = rec.poses[rows][:, mask, :3]
        return float(np.nanmax(np.abs(p - p[0])))

    assert moved(robot, 1) > 0.1 and moved(robot, 2) > 0.1
    assert moved(drawer, 1) == 0.0 and moved(drawer, 2) > 0.3  # the drawer slides out 0.6 m


def _local(pose, p):
    """World point ``p`` in the frame of a spec ``pose`` (xyz, quat xyzw)."""
    from vkc_up.motion.ik import quat_to_matrix

    return quat_to_matrix(pose.quat).T @ (np.asarray(p, float) - np.asarray(pose.xyz, float))


@pytest.mark.slow
def test_arena_end_to_end():
    """The README's demo task through run_task: ten actions, each timed, verified and replayed
    without a collision; at the end (in the execution world, which only saw the timed trajectories)
    the cabinet door is closed, the cube lies on a shelf inside the cabinet and the stick is back on
    its table."""
    task = vkc_up.get_task("arena")
    run = run_task(task, seed=0, out=None, render=False, evaluations=BUDGET)
    assert run.success, run.reason
    assert len(run.actions) == 10 and [a.status for a in run.actions] == ["ok"] * 10
    for a in run.actions:
        assert a.verified and a.replay_states > 0 and a.replay_collisions == 0, a
        assert a.sync_error < 1e-3
    assert [a.kind for a in run.actions][2] == "place-pushed"  # the cube pushed out through the stick
    # the door was opened (action 6) before the cube went in, and closed again (action 10); the
    # trajectories hold the door joint as the chain runs it (inverted when the chain goes through
    # the door), so the magnitude is compared
    door = "cabinet0_cabinet_door_joint"
    # (a staged pick or place has a segment per stage: the opening's is the last of action 6's that
    # holds the door, before the release and retreat)
    opened = [seg for seg in run.segments if seg.action == run.actions[5].action
              and door in seg.trajectory.joint_names][-1].trajectory
    assert abs(opened.q[-1, list(opened.joint_names).index(door)]) == pytest.approx(1.5, abs=0.05)
    end = run.end_state
    assert end.held == []
    assert end.object_joints["cabinet0"][door] == pytest.approx(0.0, abs=0.05)
    # the cube (0.2 m) inside the carcass: x across the width (front at -w/2), y along the depth,
    # z between the floor board (0.08 m) and the top board (h - 0.02)
    cab = next(o for o in task.objects if o.name == "cabinet0")
    w, d, h = (cab.params[k] for k in ("width", "depth", "height"))
    x, y, z = _local(cab.pose, end.object_poses["marker0"][0])
    assert abs(x) < w / 2 - 0.1 and abs(y) < d / 2 - 0.1 and 0.08 + 0.1 < z < h - 0.02 - 0.1
    assert np.allclose(end.object_poses["marker0"][0], task.place("loc_cabinet_room").pose.xyz, atol=0.01)
    assert np.allclose(end.object_poses["stick0"][0][:2], task.place("loc_on_table1").pose.xyz[:2], atol=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("encoding, motion, seed, kinds", [
    # budgets count, so a seed's outcome is fixed: seed 3 ends with the arm-only opening stuck at
    # -0.27 m (the base pose sampled for it leaves the arm no way through), seed 4 opens the drawer
    ("conventional", "rrt", 4, ["move-base", "arm-operate"]),
    ("vkc", "trajopt", 0, ["pick", "place-articulated"]),
], ids=["conventional", "trajopt"])
def test_drawer_through_the_other_pipelines(encoding, motion, seed, kinds):
    """The drawer opened through the conventional encoding (base move, then an arm-only open) and
    through the trajopt back-end: every action timed, verified, replayed without a collision, and the
    drawer out at its goal (0.6 m) in the execution world."""
    run = run_task("drawer", encoding=encoding, motion=motion, seed=seed, out=None, render=False,
                   evaluations=BUDGET)
    assert run.success, run.reason
    assert [a.kind for a in run.actions] == kinds and all(a.ok for a in run.actions)
    for a in run.actions:
        assert a.verified and a.duration_s > 0 and a.replay_states > 0 and a.replay_collisions == 0
        assert a.sync_error < 1e-3
    assert run.actions[-1].closed_chain_checked  # the drawer's case stays put along the timed opening
    assert run.end_state.object_joints["drawer0"]["drawer0_base_drawer_joint"] == pytest.approx(0.6, abs=0.05)
    assert run.end_state.held == []


def test_state_error_sees_a_moved_object():
    from vkc_up.motion.results import RobotState

    a = RobotState((0.0, 0.0, 0.0), {"j": 0.0}, object_poses={"o": ((0, 0, 0), (0, 0, 0, 1))})
    b = a.copy()
    assert state_error(a, b) == 0.0
    b.object_poses["o"] = ((0.0, 0.01, 0.0), (0, 0, 0, 1))
    assert state_error(a, b) == pytest.approx(0.01)
    b.held = ["o"]
    assert state_error(a, b) == float("inf")


# ------------------------------------------------------------------ bad input: raised before motion
def test_missing_urdf_is_named(tmp_path, task_files):
    out = tmp_path / "out"
    with pytest.raises(TaskSpecError, match=r"object 'drawer0': model file .*nowhere/drawer.urdf does not exist"):
        run_task(task_files.write(task_files.missing_urdf()), out=out)
    assert not out.exists()


def test_malformed_urdf_fails_before_motion(tmp_path, task_files):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'></joint></robot>")
    d = drawer().to_dict()
    d["objects"][0]["model"] = str(bad)
    out = tmp_path / "out"
    with pytest.raises(VkcError, match="drawer"):
        run_task(task_files.write(d), out=out)
    assert not out.exists()


def test_unreachable_goal_is_a_planning_error(tmp_path, task_files):
    out = tmp_path / "out"
    # the default planner (bfws) is incomplete: it reports not_found, never a proof of unsolvability
    with pytest.raises(PlanningError, match=r"no plan reaches the goal \(not_found"):
        run_task(task_files.write(task_files.unsolvable()), out=out)
    assert not out.exists()


def test_unwritable_output_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(VkcError, match="is a file"):
        check_output_dir(f)
    with pytest.raises(VkcError, match="cannot be created"):
        check_output_dir(f / "sub")
    with pytest.raises(VkcError, match="cannot be written"):  # /proc refuses files, even to root
        run_task("drawer", out="/proc/vkc_up_no/demo")


@pytest.mark.parametrize("kw, err, needle", [
    ({"encoding": "pddl"}, TaskSpecError, "unknown encoding 'pddl'"),
    ({"motion": "prm"}, MotionError, "unknown motion planner 'prm'"),
    ({"timing": "linear"}, TimingError, "unknown timing method 'linear'"),
    ({"rate_hz": 0}, VkcError, "rate_hz must be a finite number > 0"),
    ({"attempts": 0}, VkcError, "attempts must be a whole number >= 1"),
    ({"animation": "demo.avi"}, VkcError, "use a .gif or .mp4"),
    ({"animation": "sub/demo.gif"}, VkcError, "give a file name"),
    ({"backtracks": -1}, VkcError, "motion.budget.backtracks must be a whole number >= 0"),
    ({"width": 8}, VkcError, "render.width must be a whole number >= 16"),
    ({"record_hz": 0}, VkcError, "record.record_hz must be a finite number > 0"),
    ({"recording": "run.rrd"}, VkcError, "give a file name ending in .npz"),
    ({"evaluation": 5}, VkcError, "unknown pipeline option 'evaluation' \\(did you mean 'evaluations'"),
    ({"evaluations": 0}, VkcError, "motion.budget.evaluations must be a whole number >= 1"),
    ({"time_limit_s": -1.0}, VkcError, "motion.budget.time_limit_s must be a finite number > 0"),
])
def test_bad_options(tmp_path, kw, err, needle):
    with pytest.raises(err, match=needle):
        run_task("drawer", out=tmp_path / "o", **kw)
    assert not (tmp_path / "o").exists()


def test_flat_overrides_reach_their_groups():
    o = PipelineOptions().with_overrides(motion="trajopt", timing="ruckig", evaluations=30_000, render=False,
                                         replay_tolerance=2e-3, width=96, seed=3)
    assert (o.motion.backend, o.timing.method, o.motion.budget.evaluations, o.seed) == ("trajopt", "ruckig", 30_000, 3)
    assert not o.render.enabled and o.render.width == 96 and o.replay.tolerance == 2e-3 and o.replay.enabled
    # a whole group replaces the group; flat names then apply on top of it
    o2 = o.with_overrides(motion=MotionStage(budget=MotionBudget(attempts=5)), growth=2.0)
    assert (o2.motion.backend, o2.motion.budget.attempts, o2.motion.budget.growth) == ("rrt", 5, 2.0)
    assert o.motion.budget.attempts == MotionStage().budget.attempts  # the original is untouched


def test_a_flat_value_where_a_group_belongs(tmp_path):
    with pytest.raises(VkcError, match="option motion must be a MotionStage, got 'trajopt'"):
        prepare("drawer", PipelineOptions(motion="trajopt"), tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_unknown_task():
    with pytest.raises(TaskSpecError, match="unknown task 'kitchen'"):
        run_task("kitchen")


def test_api_is_exported():
    assert vkc_up.run_task is run_task and vkc_up.PipelineOptions is PipelineOptions


@pytest.mark.slow
def test_articulated_place_settles_within_the_joint_goal_tolerance():
    """A closed-chain place that stopped 0.01 m short of the goal (within the authors' +-0.05) is
    planned to the value reached, counts as done and says by how much it fell short."""
    from vkc_up.motion.actions import ActionRunner, MotionOptions
    from vkc_up.motion.results import ActionResult
    from vkc_up.motion.session import MotionSession
    from vkc_up.motion.plan_exec import PlanStep, settle_within_tolerance
    from vkc_up.pipeline import world_options

    task = drawer()
    s = MotionSession(task, world_options=world_options(PipelineOptions()))
    try:
        runner = ActionRunner(s, MotionOptions(strict=False, budget=MotionBudget(evaluations=BUDGET)), seed=0)
        assert runner.execute("(pick-vkc drawer0 drawer0_closed vkc)",
                              next_action="(place-vkc drawer0 drawer0_opened vkc)").success
        action = "(place-vkc drawer0 drawer0_opened vkc)"
        jname, goal_vkc = s.vkc_value("drawer0", "drawer0_base_drawer_joint", 0.6)
        short = ActionResult(action, "place-articulated", False, "stopped",
                             reached=goal_vkc - 0.01 * (1 if goal_vkc > 0 else -1))
        step = PlanStep(action, short, "constraint violated: cannot advance")
        settle_within_tolerance(runner, step, short, 0.005)  # outside the tolerance
        assert step.result is short and step.note == ""
        settle_within_tolerance(runner, step, short, 0.05)
        out = step.result
        assert out is not short and out.success and s.vkc.attached == []
        assert abs(s.state().object_joints["drawer0"]["drawer0_base_drawer_joint"] - 0.59) < 1e-3
        assert "stopped 0.0100 short of drawer0_opened" in step.note and step.reason == ""
    finally:
        s.close()


def test_the_wall_clock_cap_ends_the_run_with_status_timeout():
    """``time_limit_s`` is an outer cap only: when it has passed, the action being planned is
    recorded as ``timeout``, the rest as skipped, and the run's status is ``timeout``."""
    run = run_task("drawer", seed=0, out=None, render=False, time_limit_s=1e-6)
    assert not run.success and run.status == "timeout"
    assert [a.status for a in run.actions] == ["timeout", "skipped"]
    assert "time limit of 1e-06 s reached while motion planning" in run.actions[0].reason
