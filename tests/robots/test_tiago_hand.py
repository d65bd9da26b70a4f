"""TIAGo's Hey5 hand (``erd_tiago``) grasps the cubes and the drawer and door handles through
``vkc-up demo``: every action succeeds, every segment verifies, and the replay meets no contact but
the hand's with what it holds, from the approach to the end of the retreat (the replay counts any
other). Its open fingers reach 9.5 cm past the TCP, so a handle's pre-grasp backs off that much
further (:func:`~vkc_up.motion.kinds.grasp_stages.approach_distances`); without it the fingers touch
the handle before the approach, and without the stages the run is not staged at all.
"""

from __future__ import annotations

import json

import pytest
from robot_texts import needs_erd

from vkc_up.cli import main


@needs_erd
@pytest.mark.slow
@pytest.mark.parametrize("task", [["--task", "drawer"], ["--task", "door"], ["--task", "rearrange", "--objects", "2"]],
                         ids=["drawer", "door", "rearrange"])
def test_the_hey5_hand_grasps_with_contact_only_while_it_holds(task, tmp_path, capfd):
    out = tmp_path / "out"
    assert main(["demo", *task, "--robot", "erd_tiago", "--out", str(out), "--no-render"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["n_succeeded"] == len(summary["actions"])
    assert all(a["replay_collisions"] == 0 and a["verified"] for a in summary["actions"])
    plan = json.loads((out / "trajectory.json").read_text())
    assert any(n.startswith("hand_") for n in plan["joint_names"])  # the Hey5's joints are columns
