"""``vkc-up demo``: one drawer run through the CLI, and every bad input: one line, exit 2, nothing written."""

from __future__ import annotations

import json

import pytest

from vkc_up.cli import main


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("make", [
    lambda f: (["--task", "kitchen"], "unknown task 'kitchen'"),
    lambda f: (["--task", "drawer", "--objects", "3"], "has a fixed set of objects"),
    lambda f: (["--task", f.write(f.missing_urdf())], "model file"),
    lambda f: (["--task", f.write(f.unsolvable())], "no plan reaches the goal"),
    lambda f: (["--task", "drawer", "--out", "/proc/vkc_up_no/x"], "cannot be written"),
    lambda f: (["--task", "drawer", "--robot", "r2d2"], "neither a robot file nor a shipped robot"),
], ids=["unknown-task", "objects-of-a-fixed-task", "missing-urdf", "unsolvable", "unwritable-out",
        "unknown-robot"])
def test_bad_input_one_line_exit_2(tmp_path, capsys, task_files, make):
    extra, needle = make(task_files)
    out = tmp_path / "out"
    argv = ["demo"] + extra + ([] if "--out" in extra else ["--out", str(out)])
    code, stdout, err = run(argv, capsys)
    assert code == 2
    msg = [ln for ln in err.splitlines() if ln.startswith("vkc-up demo: error:")]
    assert len(msg) == 1 and needle in msg[0], err
    assert not out.exists()


def test_bad_choice_is_argparse_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["demo", "--motion", "prm"])
    assert e.value.code == 2


@pytest.mark.slow
def test_demo_drawer_json(tmp_path, capsys):
    """One CLI run end to end: Ruckig timing, JSON summary on stdout, one progress line per action
    and stage on stderr, the output files."""
    out = tmp_path / "d"
    code, stdout, err = run(["demo", "--task", "drawer", "--timing", "ruckig", "--no-render", "--json",
                             "--budget", "180000", "--out", str(out)], capsys)
    doc = json.loads(stdout)
    assert code == 0, doc["reason"]
    assert doc["success"] and doc["timing"] == "ruckig" and doc["encoding"] == "vkc"
    assert [a["kind"] for a in doc["actions"]] == ["pick", "place-articulated"]
    assert doc["actions"][1]["closed_chain_checked"]
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "recording.npz", "summary.json",
                                                     "trajectory.csv", "trajectory.json"]
    lines = [ln for ln in err.splitlines() if ln.startswith("[")]
    assert len(lines) == 4 and "motion planned" in lines[0] and "(place-vkc drawer0" in lines[3]
    assert " ok " in lines[3]


@pytest.mark.slow
@pytest.mark.slow
def test_demo_runs_a_task_with_another_robot(tmp_path, capsys):
    out = tmp_path / "p"
    code, stdout, err = run(["demo", "--task", "drawer", "--robot", "panda", "--no-render", "--json",
                             "--budget", "180000", "--out", str(out)], capsys)
    doc = json.loads(stdout)
    assert code == 0, doc["reason"]
    assert all(a["verified"] and a["replay_collisions"] == 0 for a in doc["actions"])


def test_demo_exit_1_names_the_failed_action(tmp_path, capsys, task_files):
    """A task whose plan is fine but whose place no arm can reach (2.6 m up): the pick is done,
    the place fails in the motion stage, ``vkc-up demo`` exits 1, and summary.json records both
    actions with the failure's stage and reason; the one timed segment is still written."""
    out = tmp_path / "d"
    task = task_files.write(task_files.unreachable_place(), "high_shelf.yaml")
    code, stdout, err = run(["demo", "--task", task, "--no-render", "--json", "--budget", "30000",
                             "--out", str(out)], capsys)
    assert code == 1, err
    summary = json.loads((out / "summary.json").read_text())
    assert json.loads(stdout) == summary
    assert summary["success"] is False and summary["n_actions"] == 2 and summary["n_succeeded"] == 1
    pick, place = summary["actions"]
    assert pick["action"] == "(pick-vkc ball_1 table_1 vkc)" and pick["status"] == "ok"
    assert place["action"] == "(place-vkc ball_1 table_2 vkc)"
    assert (place["status"], place["stage"]) == ("failed", "motion")
    assert "no IK to put 'ball_1' at 'table_2'" in place["reason"]
    assert summary["reason"].startswith("action 2 (place-vkc ball_1 table_2 vkc) failed (motion)")
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "recording.npz", "summary.json",
                                                     "trajectory.csv", "trajectory.json"]
    assert "FAILED" in err
    # the recording shows where it failed: the pick moved, the place has a failure marker there
    from vkc_up.viz.recording import read_recording

    rec = read_recording(out / "recording.npz")
    assert not rec.success and [a.status for a in rec.actions] == ["ok", "failed"]
    pick, place = rec.actions
    assert pick.t1 > pick.t0 and place.t0 == place.t1 == pytest.approx(rec.duration)
    (marker,) = rec.markers
    assert (marker.kind, marker.action) == ("failure", 2) and "no IK to put 'ball_1'" in marker.text
    assert marker.t == pytest.approx(rec.duration)
