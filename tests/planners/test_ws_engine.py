"""The UP engines registered by `import vkc_up`: OneshotPlanner(name="iws") and friends."""

import pytest
import unified_planning.shortcuts as ups
from unified_planning.engines import PlanGenerationResultStatus
from unified_planning.engines.mixins.anytime_planner import AnytimeGuarantee

import vkc_up  # noqa: F401  (registers the engines)
from vkc_up.domains import build_problem
from vkc_up.scene.generators import rearrange
from vkc_up.errors import PlanningError

ups.get_environment().credits_stream = None


@pytest.mark.parametrize("name", ["iws", "siw", "bfws"])
def test_oneshot_planner_by_name(name):
    problem = build_problem(rearrange(3, seed=4), "vkc")
    with ups.OneshotPlanner(name=name) as planner:
        result = planner.solve(problem, timeout=20)
    assert result.status == PlanGenerationResultStatus.SOLVED_SATISFICING
    with ups.PlanValidator(problem_kind=problem.kind) as validator:
        assert validator.validate(problem, result.plan)
    assert int(result.metrics["nodes_generated"]) > 0
    assert result.engine_name == name


def test_params_reach_the_search():
    # rearrange(3, seed=0) needs width 2: IW(1) alone (no breadth-first fallback) cannot solve it, IW(2) can
    problem = build_problem(rearrange(3, seed=0), "vkc")
    with ups.OneshotPlanner(name="iws", params={"max_width": 1, "brfs": False}) as planner:
        narrow = planner.solve(problem)
    assert narrow.status == PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY
    assert narrow.plan is None
    with ups.OneshotPlanner(name="iws", params={"max_width": 2, "brfs": False}) as planner:
        wide = planner.solve(problem)
    assert wide.status == PlanGenerationResultStatus.SOLVED_SATISFICING
    assert wide.metrics["width"] == "2"
    assert int(wide.metrics["nodes_generated"]) > int(narrow.metrics["nodes_generated"]) > 0


def test_bad_params_are_named():
    with pytest.raises(PlanningError, match="unknown parameter.*depth"):
        ups.OneshotPlanner(name="siw", params={"depth": 3})
    with pytest.raises(PlanningError, match="max_width"):
        ups.OneshotPlanner(name="bfws", params={"max_width": 0})


@pytest.mark.slow
def test_anytime_bfws_yields_strictly_shorter_valid_plans():
    problem = build_problem(rearrange(8, seed=5), "conventional")
    with ups.AnytimePlanner(name="bfws") as planner:
        assert planner.ensures(AnytimeGuarantee.INCREASING_QUALITY)
        assert not planner.ensures(AnytimeGuarantee.OPTIMAL_PLANS)
        results = list(planner.get_solutions(problem, timeout=120))
    assert len(results) >= 2  # k-BFWS's first plan is not the shortest on this task
    assert all(r.status == PlanGenerationResultStatus.INTERMEDIATE for r in results)
    lengths = [len(r.plan.actions) for r in results]
    assert lengths == sorted(set(lengths), reverse=True)  # strictly decreasing
    with ups.PlanValidator(problem_kind=problem.kind) as validator:
        for r in results:
            assert validator.validate(problem, r.plan)


def test_plan_length_bound_prunes_the_search():
    # two of the three balls must move (pick + place each): 4 actions is the shortest plan
    problem = build_problem(rearrange(3, seed=0), "vkc")
    with ups.OneshotPlanner(name="bfws") as planner:
        first = planner.solve(problem)
    assert len(first.plan.actions) == 4
    with ups.OneshotPlanner(name="bfws", params={"plan_length_bound": 4}) as planner:
        assert planner.solve(problem).status == PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY
    with ups.OneshotPlanner(name="bfws", params={"plan_length_bound": 5}) as planner:
        assert len(planner.solve(problem).plan.actions) == 4
    with pytest.raises(PlanningError, match="plan_length_bound applies to bfws only"):
        ups.OneshotPlanner(name="iws", params={"plan_length_bound": 3})
