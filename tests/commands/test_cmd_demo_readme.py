"""The ``vkc-up demo`` commands README.md shows, run through the command line.

Each runs the real pipeline (task plan, motion, timing, replay; the default one renders the GIF) and is
checked on what a user gets: the exit status, ``summary.json`` (also printed with ``--json``) and the
files in ``--out``. They run with the default budget, as the README's commands do: budgets count
evaluations, so a seed's outcome is the same on any machine at any load.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from vkc_up.cli import main
from vkc_up.kinematics import se3
from vkc_up.timing import read_trajectory
from vkc_up.viz.recording import read_recording


def demo(argv, out, capsys) -> dict:
    code = main(["demo", *argv, "--json", "--out", str(out)])
    summary = json.loads(capsys.readouterr().out)
    assert code == 0, summary["reason"]
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["n_succeeded"] == summary["n_actions"] == len(summary["actions"])
    for a in summary["actions"]:
        assert a["status"] == "ok" and a["verified"] and a["duration_s"] > 0, a
        assert a["replay_states"] > 0 and a["replay_collisions"] == 0 and a["sync_error"] < 1e-3, a
    return summary


@pytest.mark.slow
def test_default_demo_is_the_arena_with_its_animation(tmp_path, capsys):
    """``vkc-up demo``: the arena tool-use task, ten pick / place actions, and ``demo.gif``."""
    import imageio.v3 as iio

    out = tmp_path / "demo-arena"
    summary = demo([], out, capsys)
    assert (summary["task"], summary["encoding"], summary["motion"], summary["timing"]) == \
        ("arena", "vkc", "rrt", "toppra")
    assert len(summary["actions"]) == 10 and summary["actions"][2]["kind"] == "place-pushed"
    assert sorted(p.name for p in out.iterdir()) == ["demo.gif", "plan.json", "recording.npz", "summary.json",
                                                     "trajectory.csv", "trajectory.json"]
    frames = iio.imread(out / "demo.gif", index=None)
    assert frames.ndim == 4 and len(frames) > 10 and frames.shape[-1] in (3, 4)
    assert len({f.tobytes() for f in frames[:: max(1, len(frames) // 10)]}) > 1  # the robot moves


def _final(segments, joint: str) -> float:
    seg = next(s for s in reversed(segments) if joint in s.joint_names)
    return float(seg.q[-1, list(seg.joint_names).index(joint)])


@pytest.mark.slow
@pytest.mark.parametrize("argv, kinds", [
    (["--task", "drawer", "--domain", "conventional", "--seed", "4"], ["move-base", "arm-operate"]),
    (["--task", "drawer", "--motion", "trajopt"], ["pick", "place-articulated"]),
], ids=["conventional", "trajopt"])
def test_drawer_through_the_other_encoding_and_planner(tmp_path, capsys, argv, kinds):
    """``--domain conventional`` (a base move, then an arm-only open) and ``--motion trajopt``: the
    drawer ends 0.6 m out in the written trajectory, its case held along the opening, and the
    execution world agrees with the planning world after each action (``sync_error``). (These two
    pipelines are run here only, through the command line.)"""
    out = tmp_path / "d"
    summary = demo([*argv, "--no-render"], out, capsys)
    assert [a["kind"] for a in summary["actions"]] == kinds
    assert summary["actions"][-1]["closed_chain_checked"]
    segments, _doc = read_trajectory(out)
    assert abs(_final(segments, "drawer0_base_drawer_joint")) == pytest.approx(0.6, abs=0.05)


@pytest.mark.slow
def test_rearrange_with_objects_moves_each_ball_to_its_goal_table(tmp_path, capsys):
    """``--task rearrange --objects 2 --seed 1``: the generated task (README: ``--objects 4``, two
    here to keep the test short), every ball carried by one pick and one place, each action's
    segments (one per grasp stage) together in plan order, and each ball, at the end of the
    recording, resting on the table its place named."""
    out = tmp_path / "r"
    summary = demo(["--task", "rearrange", "--objects", "2", "--seed", "1", "--no-render"], out, capsys)
    plan = json.loads((out / "plan.json").read_text())
    steps = [a["action"] for a in summary["actions"]]
    assert steps == plan["plan"] and len(steps) % 2 == 0 and len(steps) >= 2
    picks, places = steps[0::2], steps[1::2]
    assert all(p.startswith("(pick-vkc ball_") for p in picks) and all(p.startswith("(place-vkc ball_")
                                                                         for p in places)
    assert [p.split()[1] for p in picks] == [p.split()[1] for p in places]
    segments, _doc = read_trajectory(out)
    assert [s.index for s in segments] == sorted(s.index for s in segments)
    runs = [a for k, a in enumerate(s.action for s in segments) if k == 0 or a != segments[k - 1].action]
    assert runs == steps and all(np.isfinite(s.q).all() for s in segments)
    rec = read_recording(out / "recording.npz")
    for place in places:
        ball, table = place.split()[1:3]
        on, under = (next(i for i, n in enumerate(rec.nodes) if n.owner == name) for name in (ball, table))
        p, c = rec.poses[-1, on, :3], rec.poses[-1, under]
        local = se3.quat_to_matrix(c[3:]).T @ (p - c[:3])
        half_table, half_ball = np.asarray(rec.nodes[under].size) / 2, rec.nodes[on].size[2] / 2
        assert np.all(np.abs(local[:2]) <= half_table[:2]), (place, local)
        assert local[2] == pytest.approx(half_table[2] + half_ball, abs=0.01), (place, local)
