"""Every plan passes the plan check before `solve` returns it: corrupt plans are rejected, naming the step."""

import pytest
from unified_planning.plans import SequentialPlan

from vkc_up.domains import build_problem
from vkc_up.scene.generators import rearrange
from vkc_up.errors import PlanningError
from vkc_up.planners import solve, validate_plan


@pytest.fixture(scope="module", params=["bfws", "fd:lama-first"])
def solved(request):
    problem = build_problem(rearrange(3, seed=0), "vkc")
    res = solve(problem, request.param, timeout_s=60)
    assert res.solved, res.message
    assert res.stats.time_validate_s > 0  # solve ran the validation on its own plan
    return problem, res


def test_the_returned_plan_is_valid(solved):
    problem, res = solved
    assert validate_plan(problem, res.up_plan) >= 0


def test_a_step_whose_precondition_fails_is_rejected_and_named(solved):
    problem, res = solved
    steps = res.up_plan.actions
    assert str(steps[0]).startswith("pick-vkc") and str(steps[1]).startswith("place-vkc")
    corrupt = SequentialPlan(steps[1:], problem.environment)  # place before the pick it needs
    with pytest.raises(PlanningError, match=r"step 1 \(place-vkc .*\): precondition carry\(.*\) does not hold"):
        validate_plan(problem, corrupt)


def test_a_plan_that_misses_a_goal_is_rejected_and_names_the_goal(solved):
    problem, res = solved
    last = res.up_plan.actions[-1]
    corrupt = SequentialPlan(res.up_plan.actions[:-1], problem.environment)
    obj, place = (str(p) for p in last.actual_parameters[:2])
    with pytest.raises(PlanningError, match=rf"goal .*objConf\({obj}, {place}\).* does not hold"):
        validate_plan(problem, corrupt)
