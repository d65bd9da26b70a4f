"""A ``vkc-up`` run ended by a signal leaves no process and no temporary folder (issue 24, rows 1 and 7).

Real runs in real child processes: a large rearrangement keeps Fast Downward's blind A* (or LAPKT's
IW in its worker) busy long enough for the signal to arrive mid-search.
"""

from __future__ import annotations

import signal
import time

import pytest
from cli_process import kill_all, start, temp_left, wait_for_child, wait_gone

FD_ARGS = ["plan", "--task", "rearrange", "--objects", "30", "--planner", "fd:astar-blind", "--timeout", "100"]
IW_ARGS = ["plan", "--task", "rearrange", "--objects", "60", "--planner", "iws", "--timeout", "100"]


#: how long after the child appears the signal is sent: past reading its task, into the search
SETTLE_S = 2.5


def _interrupt(tmp_path, args, child, sig):
    tmpdir = tmp_path / "tmp"
    proc = start(args, tmpdir, tmp_path)
    try:
        wait_for_child(proc, tmpdir, child)
        time.sleep(SETTLE_S)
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
