"""A ``vkc-up`` run ended by a signal leaves no process and no temporary folder (issue 24, rows 1 and 7).

Real runs in real child processes: a large rearrangement keeps Fast Downward's blind A* (or LAPKT's
IW in its worker) busy long enough for the signal to arrive mid-search.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest
from cli_process import kill_all, start, temp_left, wait_for_child, wait_gone

FD_ARGS = ["plan", "--task", "rearrange", "--objects", "30", "--planner", "fd:astar-blind", "--timeout", "100"]
IW_ARGS = ["plan", "--task", "rearrange", "--objects", "60", "--planner", "iws", "--timeout", "100"]


#: how long after the child appears the signal is sent: past reading its task, into the search
SETTLE_S = 2.5


def _interrupt(tmp_path, args, child, sig, settle_s=SETTLE_S):
    tmpdir = tmp_path / "tmp"
    proc = start(args, tmpdir, tmp_path)
    try:
        wait_for_child(proc, tmpdir, child)
        time.sleep(settle_s)
        assert proc.poll() is None, "the run ended before the signal"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
        return proc.returncode, err, wait_gone(tmpdir), temp_left(tmpdir)
    finally:
        proc.kill()
        kill_all(tmpdir)


@pytest.mark.parametrize("sig", [signal.SIGTERM, pytest.param(signal.SIGINT, marks=pytest.mark.slow),
                                 pytest.param(signal.SIGHUP, marks=pytest.mark.slow)])
def test_signal_ends_fast_downward_and_removes_temp_folders(tmp_path, sig):
    code, err, left, temp = _interrupt(tmp_path, FD_ARGS, "downward", sig)
    assert code == (130 if sig == signal.SIGINT else 128 + sig)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert left == {}, "orphaned processes"
    assert temp == [], "temporary folders left"


def test_sigterm_ends_the_lapkt_worker_and_removes_its_folder(tmp_path):
    code, err, left, temp = _interrupt(tmp_path, IW_ARGS, "lapkt_worker", signal.SIGTERM)
    assert code == 128 + signal.SIGTERM
    assert "Traceback" not in err
    assert left == {}, "orphaned processes"
    assert temp == [], "temporary folders left"


@pytest.mark.slow
def test_children_die_when_the_parent_is_killed_outright(tmp_path):
    """SIGKILL runs no cleanup in the parent: the parent-death signal ends the child all the same."""
    tmpdir = tmp_path / "tmp"
    proc = start(FD_ARGS, tmpdir, tmp_path)
    try:
        wait_for_child(proc, tmpdir, "downward")
        time.sleep(SETTLE_S)
        proc.kill()
        proc.wait(timeout=10)
        # at once: an orphan would end too, later, by SIGPIPE when it next writes to the dead parent's pipe
        assert wait_gone(tmpdir, timeout_s=1.0) == {}
    finally:
        kill_all(tmpdir)


def test_a_small_address_space_limit_is_kept_not_a_start_up_error(tmp_path):
    """``ulimit -v`` below the LAPKT worker's 4 GiB: the worker starts under the smaller limit."""
    tmpdir = tmp_path / "tmp"
    proc = start(["plan", "--task", "rearrange", "--objects", "8", "--planner", "bfws"], tmpdir, tmp_path,
                 memory_limit_bytes=3 << 30)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert "solved" in out and "Traceback" not in err
    assert wait_gone(tmpdir) == {} and temp_left(tmpdir) == []


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _wait_for(predicate, proc, timeout_s=120.0, poll_s=0.1):
    end = time.monotonic() + timeout_s
    while not predicate():
        assert proc.poll() is None, f"the run ended first: {proc.stderr.read()}"
        assert time.monotonic() < end, "timed out"
        time.sleep(poll_s)


@pytest.mark.slow
def test_an_interrupted_run_keeps_what_another_run_wrote_into_its_new_folder(tmp_path):
    """Row 2: run A creates D, run B completes into D, A is interrupted: B's outputs stay whole."""
    out = tmp_path / "D"
    a = start(["demo", "--task", "arena", "--out", str(out), "--no-render"], tmp_path / "tmp_a", tmp_path)
    try:
        _wait_for(out.is_dir, a)  # A has planned and created D; its motion planning takes a while
        b = start(["demo", "--task", "drawer", "--out", str(out), "--no-render"], tmp_path / "tmp_b", tmp_path)
        assert b.wait(timeout=180) == 0, b.stderr.read()
        kept = _snapshot(out)
        assert json.loads(kept["summary.json"])["task"] == "drawer"
        assert a.poll() is None, "run A ended before it could be interrupted"
        a.send_signal(signal.SIGINT)
        assert a.wait(timeout=60) == 130
        assert _snapshot(out) == kept
        assert temp_left(tmp_path / "tmp_a") == [] and wait_gone(tmp_path / "tmp_a") == {}
    finally:
        a.kill()
        kill_all(tmp_path / "tmp_a")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_run_stopped_while_writing_leaves_the_previous_run_whole(tmp_path, sig):
    """Row 4: a seed-1 run signalled while it renders into a folder holding a finished seed-0 run
    leaves the seed-0 run as it was: no mix, no half-written animation, no temporary folder."""
    out = tmp_path / "out"
    first = start(["demo", "--task", "drawer", "--out", str(out)], tmp_path / "tmp0", tmp_path)
    assert first.wait(timeout=180) == 0, first.stderr.read()
    before = _snapshot(out)
    tmpdir = tmp_path / "tmp1"
    second = start(["demo", "--task", "drawer", "--seed", "1", "--out", str(out)], tmpdir, tmp_path)
    try:
        # writing its outputs: that phase lasts well under a second, so look often
        _wait_for(lambda: any(out.glob(".vkc-run-*/plan.json")), second, poll_s=0.002)
        second.send_signal(sig)
        second.wait(timeout=60)
        assert second.returncode in (0, 130 if sig == signal.SIGINT else 128 + sig)
        after = _snapshot(out)
        if after != before:  # the signal came during the commit, which finishes first: the new run, whole
            summary = json.loads(after["summary.json"])
            assert summary["seed"] == 1 and set(after) == set(before)
            assert {Path(p).name for p in summary["outputs"].values()} == set(after)
        assert temp_left(tmpdir) == [] and wait_gone(tmpdir) == {}
    finally:
        second.kill()
        kill_all(tmpdir)


#: the arena (ten actions, the animation rendered) outlasts the settling time on a fast machine,
#: where the drawer's demo can end within it
DEMO_ARGS = ["demo", "--task", "arena"]
#: the execution child starts with the motion planning, which the signal should interrupt
DEMO_SETTLE_S = 1.0


@pytest.mark.parametrize("sig", [signal.SIGTERM, pytest.param(signal.SIGINT, marks=pytest.mark.slow)])
def test_signal_ends_the_demo_and_its_execution_process(tmp_path, sig):
    """The demo's execution world runs in a child process: a signal mid-run ends both, leaves no
    output folder and no temporary folder."""
    out = tmp_path / "out"
    code, err, left, temp = _interrupt(tmp_path, [*DEMO_ARGS, "--out", str(out)], "execution_child", sig,
                                       settle_s=DEMO_SETTLE_S)
    assert code == (130 if sig == signal.SIGINT else 128 + sig)
    assert "Traceback" not in err
    assert left == {}, "orphaned processes"
    assert temp == [], "temporary folders left"
    assert not out.exists()


@pytest.mark.slow
def test_the_execution_process_dies_when_the_demo_is_killed_outright(tmp_path):
    tmpdir = tmp_path / "tmp"
    proc = start([*DEMO_ARGS, "--out", str(tmp_path / "out")], tmpdir, tmp_path)
    try:
        wait_for_child(proc, tmpdir, "execution_child")
        time.sleep(DEMO_SETTLE_S)
        proc.kill()
        proc.wait(timeout=10)
        assert wait_gone(tmpdir, timeout_s=1.0) == {}
    finally:
        kill_all(tmpdir)


@pytest.mark.slow
def test_a_killed_execution_process_ends_the_demo_with_one_line(tmp_path):
    tmpdir, out = tmp_path / "tmp", tmp_path / "out"
    proc = start([*DEMO_ARGS, "--out", str(out)], tmpdir, tmp_path)
    try:
        child = wait_for_child(proc, tmpdir, "execution_child")
        time.sleep(1.0)
        os.kill(child, signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 2
        assert err.strip().splitlines()[-1].endswith("the execution process ended unexpectedly (killed by SIGKILL)")
        assert "Traceback" not in err
        assert not out.exists() and wait_gone(tmpdir) == {} and temp_left(tmpdir) == []
    finally:
        proc.kill()
        kill_all(tmpdir)
