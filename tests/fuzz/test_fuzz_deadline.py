"""One deadline for the whole call: ``--timeout T`` covers reading, building, grounding and search."""

from __future__ import annotations

import signal
import time

import pytest

from fuzzlib import TIMEOUT_SLACK_S, Sandbox, check_invariants
from vkc_up.deadline import Deadline, DeadlineExceeded


def test_deadline_counts_down_and_raises_naming_the_stage():
    d = Deadline(0.05)
    assert 0 < d.remaining() <= 0.05 and not d.expired()
    d.check("building")
    time.sleep(0.06)
    assert d.expired() and d.remaining() == 0.0
    with pytest.raises(DeadlineExceeded, match="time limit of 0.05 s reached while grounding"):
        d.check("grounding")
    assert Deadline(None).remaining() is None and not Deadline(None).expired()
    with pytest.raises(ValueError):
        Deadline(float("nan"))


def test_interrupting_stops_pure_python_work_and_restores_the_alarm_handler():
    before = signal.getsignal(signal.SIGALRM)
    d = Deadline(0.2)
    start = time.perf_counter()
    with pytest.raises(DeadlineExceeded, match="while parsing"):
        with d.interrupting("parsing"):
            while True:
                pass
    assert time.perf_counter() - start < 1.0
    assert signal.getsignal(signal.SIGALRM) is before
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    with Deadline(5.0).interrupting("quick"):  # a block that ends in time is not disturbed
        pass


@pytest.mark.slow
def test_plan_timeout_covers_grounding_of_a_large_task():
    """256 objects take far longer than 2 s to ground; the call still ends within T + 2 s."""
    box = Sandbox()
    try:
        o = box.run(["plan", "--task", "rearrange", "--objects", "256", "--timeout", "2", "--json"])
        check_invariants(o, timeout_s=2.0)
        assert o.code == 1 and '"status": "timeout"' in o.stdout
    finally:
        box.close()


@pytest.mark.slow
def test_solve_timeout_covers_reading_the_pddl_files(tmp_path):
    """Reading and Fast Downward's front end have no check points: the timer stops them."""
    box = Sandbox()
    try:
        o = box.run(["export", "--task", "rearrange", "--objects", "256", "--out", "r"], out="r")
        assert o.code == 0, o.stderr
        (tmp_path / "d.pddl").write_bytes((box.work / "r" / "domain.pddl").read_bytes())
        (tmp_path / "p.pddl").write_bytes((box.work / "r" / "problem.pddl").read_bytes())
        o = box.run(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--timeout", "0.5"])
        check_invariants(o, timeout_s=0.5)
        assert o.code == 1 and ("reached while reading the PDDL files" in o.stdout
                                or "reached while grounding" in o.stdout), o.stdout + o.stderr
        assert o.elapsed_s <= 0.5 + TIMEOUT_SLACK_S
    finally:
        box.close()


def test_interrupting_never_raises_inside_a_gc_callback(capfd):
    """Found by the PDDL fuzzer: the timer fired inside a garbage-collector callback, where Python
    prints the exception as "Exception ignored" on stderr and drops it; the timer now waits for its
    next tick, and the deadline still stops the block."""
    import gc

    spun = []

    def slow_callback(phase, info):
        if spun:
            return
        spun.append(phase)  # the first call spans the deadline (0.1 s): the timer fires in here
        t = time.perf_counter()
        while time.perf_counter() - t < 0.25:
            pass

    gc.callbacks.append(slow_callback)
    try:
        with pytest.raises(DeadlineExceeded):
            with Deadline(0.1).interrupting("parsing"):
                while True:  # mostly Python work, as a parser's; young-generation collections
                    [[] for _ in range(1000)]
                    gc.collect(0)
    finally:
        gc.callbacks.remove(slow_callback)
    assert spun, "the collector never ran the callback"
    assert "Exception ignored" not in capfd.readouterr().err
