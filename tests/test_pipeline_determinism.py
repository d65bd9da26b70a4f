"""A seed decides the run: the same task and seed give byte-identical outputs on an idle machine
and beside CPU-bound processes, because every motion search is bounded by counted evaluations
(vkc_up.motion.budget), never by the clock."""

from __future__ import annotations

import json
import subprocess
import sys
from contextlib import contextmanager

import pytest

from stable_outputs import stable as _stable

from vkc_up.pipeline import run_task


@contextmanager
def _burners(n: int):
    """``n`` CPU-bound processes beside the test (ended, by their ids, on every exit path)."""
    procs = [subprocess.Popen([sys.executable, "-c", "while 1: pass"]) for _ in range(n)]
    try:
        yield
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def _outputs(task: str, out):
    run = run_task(task, seed=0, out=out, render=False)
    assert run.success, run.reason
    return ((out / "trajectory.csv").read_bytes(),
            _stable(json.loads((out / "plan.json").read_text())),
            _stable(json.loads((out / "summary.json").read_text())))


@pytest.mark.slow
@pytest.mark.parametrize("task", ["drawer", "arena"])
def test_the_same_seed_gives_the_same_outputs_under_load(task, tmp_path):
    idle = _outputs(task, tmp_path / "idle")
    with _burners(4):
        loaded = _outputs(task, tmp_path / "loaded")
    assert loaded[0] == idle[0]  # trajectory.csv, byte for byte
    assert loaded[1] == idle[1]  # plan.json without its times
    assert loaded[2] == idle[2]  # summary.json without its times: costs, attempts, evaluations
    assert all(a["evaluations"] > 0 for a in idle[2]["actions"])
