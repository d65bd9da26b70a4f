"""The execution world in a child process (``execution_process``, what ``vkc-up demo`` uses) gives
the outputs of the in-process execution, byte for byte, frames included."""

from __future__ import annotations

import dataclasses
import json

import pytest

from vkc_up.pipeline import run_task
from vkc_up.pipeline.execution_child import ExecutionChild

from stable_outputs import stable as _stable


def _outputs(out, **options):
    run = run_task("drawer", seed=0, out=out, width=96, height=72, **options)
    assert run.success, run.reason
    return ((out / "trajectory.csv").read_bytes(), (out / "demo.gif").read_bytes(),
            json.dumps(_stable(json.loads((out / "summary.json").read_text()))))


@pytest.mark.slow
def test_the_child_process_gives_the_same_outputs(tmp_path):
    assert _outputs(tmp_path / "child", execution_process=True) == _outputs(tmp_path / "here")


@pytest.mark.slow
@pytest.mark.parametrize("stale_offers", [1, 99])
def test_the_child_starts_again_when_what_it_was_sent_changed(tmp_path, monkeypatch, stale_offers):
    """Records offered during the motion planning that differ from the run's later ones (as after a
    backtrack, or a timeout in one) are replaced: the child runs the actions again from the first,
    at the next offer (1: the drawer's second action's) or at the end (99: every offer stale)."""
    offer, finish = ExecutionChild.offer, ExecutionChild.finish
    calls = []

    def stale(self, actions):
        calls.append(len(actions))
        if len(calls) <= stale_offers and not getattr(self, "finishing", False):
            actions = [(dataclasses.replace(rec, attempts=rec.attempts + 7), res) for rec, res in actions]
        offer(self, actions)

    def finishing(self, *args):
        self.finishing = True
        return finish(self, *args)

    monkeypatch.setattr(ExecutionChild, "offer", stale)
    monkeypatch.setattr(ExecutionChild, "finish", finishing)
    assert _outputs(tmp_path / "child", execution_process=True) == _outputs(tmp_path / "here")
    assert calls == [1, 2, 2]
