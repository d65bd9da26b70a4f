"""Tests of vkc_up.tasks: the two planning routes give the same plans."""

from __future__ import annotations

import pytest

from vkc_up.scene.generators import get_task
from vkc_up.tasks import needs_up, plan, plan_text


@pytest.mark.parametrize("name,kwargs", [("drawer", {}), ("door", {}), ("arena", {}),
                                         ("rearrange", {"objects": 4, "seed": 1})])
@pytest.mark.parametrize("encoding", ["vkc", "conventional"])
def test_the_pddl_text_route_finds_the_plan_of_the_up_route(name, kwargs, encoding):
    task = get_task(name, **kwargs)
    by_text = plan_text(task, encoding, "bfws", timeout_s=60)
    by_up = plan(task, encoding, "bfws", timeout_s=60)
    assert by_text.solved and by_up.solved
    assert by_text.plan == by_up.plan
    assert by_text.domain == encoding and by_text.stats.time_build_s > 0


def test_only_a_grounder_option_needs_the_up_route():
    assert needs_up("bfws:grounder=fd") and needs_up("iws:max_width=2,grounder=lifted")
    assert not needs_up("bfws") and not needs_up("fd:lama-first") and not needs_up("iws:max_width=3")
