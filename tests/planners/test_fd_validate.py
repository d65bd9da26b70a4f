"""validate_plan: the plan check of UP problems, timed, with one-line PlanningErrors."""

import time

import pytest
from unified_planning.io import PDDLReader

from vkc_up.domains import build_problem
from vkc_up.scene.generators import rearrange
from vkc_up.errors import PlanningError
from vkc_up.planners import solve, validate_plan


def test_valid_plan_returns_the_time_taken():
    pb = build_problem(rearrange(3, seed=0), "vkc")
    res = solve(pb, "fd")
    start = time.perf_counter()
    taken = validate_plan(pb, res.up_plan)
    assert 0 < taken <= time.perf_counter() - start


def test_unmet_goal_is_rejected():
    pb = build_problem(rearrange(3, seed=0), "vkc")
    first = solve(pb, "fd").plan[:1]
    plan = PDDLReader().parse_plan_string(pb, "\n".join(first))
    with pytest.raises(PlanningError, match=r"after the last step \(1 steps\): goal objConf\(.*\) does not hold"):
        validate_plan(pb, plan)


def test_plan_of_another_problem_is_rejected():
    a = build_problem(rearrange(3, seed=0), "vkc")
    b = build_problem(rearrange(3, seed=1), "conventional")
    with pytest.raises(PlanningError, match=r"step 1 \(move .*\): move is not an action of the problem"):
        validate_plan(a, solve(b, "fd").up_plan)


def test_a_validator_that_raises_becomes_one_planning_error_naming_the_problem():
    a = build_problem(rearrange(2, seed=0), "vkc")
    with pytest.raises(PlanningError, match="plan validation of problem 'rearrange-m2-s0-vkc' failed: .+"):
        validate_plan(a, "(pick-vkc ball_1 table_1 vkc)")  # text, not a UP plan
