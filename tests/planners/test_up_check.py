"""The plan simulator on UP problems agrees with UP's own validator, and names what fails."""

from pathlib import Path

import pytest
from unified_planning.engines.plan_validator import SequentialPlanValidator
from unified_planning.io import PDDLReader
from unified_planning.plans import SequentialPlan

from vkc_up.domains import build_problem
from vkc_up.scene.generators import get_task
from vkc_up.scene.generators import rearrange
from vkc_up.errors import PlanningError
from vkc_up.planners import solve
from vkc_up.planners.up_check import PlanSimulator

DATA = Path(__file__).parent / "data"


def _problems():
    yield "arena-vkc", build_problem(get_task("arena"), "vkc")
    yield "arena-conventional", build_problem(get_task("arena"), "conventional")
    yield "rearrange-conventional", build_problem(rearrange(4, seed=1), "conventional")
    yield "features", PDDLReader().parse_problem(str(DATA / "features_domain.pddl"), str(DATA / "features_p1.pddl"))


@pytest.mark.parametrize("name,problem", list(_problems()), ids=lambda x: x if isinstance(x, str) else "")
def test_the_simulator_and_ups_validator_agree_on_plans_and_their_corruptions(name, problem):
    res = solve(problem, "bfws", timeout_s=60)
    assert res.solved, res.message
    steps = list(res.up_plan.actions)
    # the plan, each plan with one step dropped, and each with two neighbours swapped
    plans = [steps] + [steps[:k] + steps[k + 1:] for k in range(len(steps))] + \
        [steps[:k] + [steps[k + 1], steps[k]] + steps[k + 2:] for k in range(len(steps) - 1)]
    sim, ups = PlanSimulator(problem), SequentialPlanValidator()
    for plan in plans:
        up_plan = SequentialPlan(plan, problem.environment)
        try:
            sim.check(up_plan)
            ours = True
        except PlanningError:
            ours = False
        assert ours == bool(ups.validate(problem, up_plan)), (name, [str(a) for a in plan])
    assert plans[0] and len(plans) > 2


def test_a_failing_step_is_named_with_its_objects():
    problem = build_problem(rearrange(3, seed=0), "vkc")
    res = solve(problem, "bfws", timeout_s=60)
    first_place = next(k for k, a in enumerate(res.up_plan.actions) if a.action.name == "place-vkc")
    corrupt = SequentialPlan(res.up_plan.actions[first_place:], problem.environment)
    with pytest.raises(PlanningError, match=r"^step 1 \(place-vkc ball_\d table_\d vkc\): precondition "
                                            r"carry\(ball_\d, vkc\) does not hold$"):
        PlanSimulator(problem).check(corrupt)
