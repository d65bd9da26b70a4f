"""BFWS(1; #g, #r) of vkc_up.planners.novelty_search on STRIPS tasks compiled from our domains."""

from vkc_up.domains import build_problem
from vkc_up.scene.generators import rearrange
from vkc_up.planners.grounding import ground
from vkc_up.planners.novelty_search import relaxed_plan_atoms, search
from vkc_up.planners.strips import compile_strips


def _strips(m: int, seed: int, encoding: str = "vkc"):
    return compile_strips(ground(build_problem(rearrange(m, seed=seed), encoding))[1])


def _replay(task, plan) -> bool:
    state = set(task.init)
    for i in plan:
        _, pre, add, dele = task.actions[i]
        if not set(pre) <= state:
            return False
        state = (state - set(dele)) | set(add)
    return set(task.goal) <= state


def test_plans_reach_the_goal_on_the_vkc_rearrangements():
    for m, seed in ((3, 0), (8, 1), (16, 2)):
        task = _strips(m, seed)
        res = search(task.actions, task.init, task.goal)
        assert res.plan is not None and _replay(task, res.plan), (m, seed)
        assert res.generated >= len(res.plan) and res.expanded > 0


def test_the_result_depends_on_the_task_only():
    task = _strips(12, 3)
    first, second = (search(task.actions, task.init, task.goal) for _ in range(2))
    assert first.plan == second.plan and first.generated == second.generated


def test_a_generated_state_budget_stops_the_search_without_a_plan():
    task = _strips(16, 0)
    res = search(task.actions, task.init, task.goal, max_generated=50)
    assert res.plan is None and not res.exhausted and res.generated == 50


def test_width_one_can_exhaust_without_a_plan():
    # the conventional encoding needs more than novelty 1 on this task: the open list runs empty
    task = _strips(6, 1, "conventional")
    res = search(task.actions, task.init, task.goal)
    assert res.plan is None and res.exhausted


def test_the_goal_true_initially_is_the_empty_plan():
    res = search([("a0", (0,), (1,), ())], [0, 1], [1])
    assert res.plan == [] and res.expanded == 0


def test_relaxed_plan_atoms_follow_the_supporters_to_the_goal():
    # 0 -a0-> 1 -a1-> 2 (goal); a2 adds 3, which the goal does not need
    actions = [("a0", (0,), (1,), ()), ("a1", (1,), (2,), ()), ("a2", (0,), (3,), ())]
    assert relaxed_plan_atoms(actions, [0], [2]) == {1, 2}


def test_the_wall_clock_caps_the_search_through_its_check():
    import pytest

    from vkc_up.deadline import DeadlineExceeded
    from vkc_up.planners.novelty_search import CHECK_EVERY

    task = _strips(64, 0)  # expands well over CHECK_EVERY states (1,447)
    calls = []

    def check():
        calls.append(1)
        if len(calls) == 2:
            raise DeadlineExceeded("the test", 1.0)

    with pytest.raises(DeadlineExceeded):
        search(task.actions, task.init, task.goal, check=check)
    free = search(task.actions, task.init, task.goal, check=lambda: None)
    assert free.plan is not None and free.expanded > 2 * CHECK_EVERY
