"""Plans resolve back into the task spec for the motion side."""

import pytest

from vkc_up.scene.generators import arena, rearrange
from vkc_up.domains.actions import parse_plan
from vkc_up.errors import PlanningError

ARENA_VKC = [
    "(pick-vkc stick0 loc_on_table1 vkc)", "(pick-vkc marker0 loc_under_table0 vkc)",
    "(place-vkc marker0 loc_on_ground vkc)", "(place-vkc stick0 loc_on_table1 vkc)",
    "(pick-vkc cabinet0 cabinet0_closed vkc)", "(place-vkc cabinet0 cabinet0_opened vkc)",
]


def test_vkc_plan_resolves_with_tool_context():
    task = arena()
    steps = parse_plan(ARENA_VKC, task)
    assert [s.verb for s in steps] == ["pick", "pick", "place", "place", "pick", "place"]
    assert steps[1].object.name == "marker0" and steps[1].via.name == "stick0"
    assert steps[1].place.tool_only and steps[2].via.name == "stick0"
    assert steps[0].via is None and steps[3].via is None and steps[4].via is None
    assert steps[5].joint_state.value == pytest.approx(-1.5) and steps[5].object.joint
    assert all(s.base is None for s in steps)  # the VKC leaves the base pose to the motion planner


def test_conventional_plan_resolves_base_poses():
    task = arena()
    steps = parse_plan(["(move base_start base_cabinet0_closed)",
                        "(open cabinet0 cabinet0_closed cabinet0_opened base_cabinet0_closed)"], task)
    closed = task.object("cabinet0").state("closed")
    assert steps[0].verb == "move" and steps[0].base == closed.base
    assert steps[1].from_state == closed and steps[1].joint_state.opens and steps[1].base == closed.base
    steps = parse_plan(["(pick ball_1 table_2 base_table_2)"], rearrange(2, seed=0))
    assert steps[0].place.name == "table_2" and steps[0].base == steps[0].place.base


@pytest.mark.parametrize("plan, needle", [
    (["(fly vkc)"], "plan action 0 '(fly vkc)': unknown action"),
    (["(pick-vkc ball_9 table_1 vkc)"], "unknown object 'ball_9'"),
    (["(pick-vkc ball_1 table_99 vkc)"], "unknown state 'table_99'"),
    (["(pick-vkc ball_1 table_1)"], "takes 3 arguments, got 2"),
    (["(move base_start table_1)"], "is not a base state"),
])
def test_bad_plans_are_named(plan, needle):
    with pytest.raises(PlanningError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        parse_plan(plan, rearrange(2, seed=0))
