"""A timed trajectory whose replay meets a contact is timed again with its spline closer to the
collision-checked path (:data:`vkc_up.pipeline.execution.RETIME_SPLINE_TOLERANCES`)."""

from __future__ import annotations

from dataclasses import replace

import pytest
from robot_texts import needs_erd

from vkc_up.pipeline import run_task
from vkc_up.pipeline.robot_swap import with_robot
from vkc_up.scene import BasePose
from vkc_up.scene.generators import get_task


@needs_erd
def test_an_opening_whose_timing_grazed_the_wall_is_timed_again_closer_to_its_path():
    """The PR2 opening the door from this start (start 15 of ``benchmarks/robots.py``) plans its
    upper arm along the wall at zero margin; timed with the default spline (up to 0.005 off the
    polyline) the replay found it 1.0 mm in the wall in 49 states. Timed again 1e-3 off, it is clear."""
    task = with_robot(get_task("door", seed=15, robot="erd_pr2"), "erd_pr2")
    task = replace(task, robot=replace(task.robot, base=BasePose(1.8854867359303047, 1.5790855566802877, 0.0)))
    run = run_task(task, seed=15, render=False, evaluations=60_000)
    assert run.success, run.reason
    pick, place = run.actions
    assert pick.retimed == 0  # a clear replay keeps the first timing
    assert place.retimed == 1 and place.replay_collisions == 0 and place.verified
    assert place.duration_s == pytest.approx(sum(s.trajectory.duration for s in run.segments if s.action == place.action))
