"""The execution world in a child process (``execution_process``, what ``vkc-up demo`` uses) gives
the outputs of the in-process execution, byte for byte, frames included."""

from __future__ import annotations

import dataclasses
import json

import pytest

from vkc_up.pipeline import run_task
from vkc_up.pipeline.execution_child import ExecutionChild

from test_pipeline_determinism import _stable


def _outputs(out, **options):
    run = run_task("drawer", seed=0, out=out, width=96, height=72, **options)
    assert run.success, run.reason
    return ((out / "trajectory.csv").read_bytes(), (out / "demo.gif").read_bytes(),
            json.dumps(_stable(json.loads((out / "summary.json").read_text()))))


@pytest.mark.slow
def test_the_child_process_gives_the_same_outputs(tmp_path):
    assert _outputs(tmp_path / "child", execution_process=True) == _outputs(tmp_path / "here")


@pytest.mark.slow
def test_the_child_starts_again_when_what_it_was_sent_is_not_final(tmp_path, monkeypatch):
    """Records sent during the motion planning that differ from the run's final ones (as after a
    timeout in a backtrack) are replaced: the child runs the actions again from the first."""
    send = ExecutionChild.send

    def stale(self, rec, result):
        send(self, dataclasses.replace(rec, attempts=rec.attempts + 7), result)

    monkeypatch.setattr(ExecutionChild, "send", stale)
    assert _outputs(tmp_path / "child", execution_process=True) == _outputs(tmp_path / "here")
