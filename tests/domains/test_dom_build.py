"""Domain building: the arena VKC plan, the plain rearrangement domain, bad encodings.

(Every generator solving in both encodings is tested in test_dom_equivalence.py.)
"""

import pytest

from vkc_up.domains import build_problem, get_task, rearrange
from vkc_up.errors import TaskSpecError
from vkc_up.planners import solve


def test_arena_vkc_plan_is_the_authors_ten_pick_place_actions():
    res = solve(build_problem(get_task("arena"), "vkc"), "fd:lazy-gbfs-ff", domain="vkc")
    assert res.status == "solved"
    verbs = [a.strip("()").split()[0] for a in res.plan]
    assert set(verbs) <= {"pick-vkc", "place-vkc"}
    assert len(res.plan) == 10
    # the cube is picked *through* the stick: the stick is held when the cube leaves under the table
    assert res.plan.index("(pick-vkc stick0 loc_on_table1 vkc)") < \
        res.plan.index("(pick-vkc marker0 loc_under_table0 vkc)") < \
        res.plan.index("(place-vkc stick0 loc_on_table1 vkc)")
    assert res.plan[-1] == "(place-vkc cabinet0 cabinet0_closed vkc)"


def test_rearrange_is_the_papers_plain_domain():
    pb = build_problem(rearrange(3, seed=0), "vkc")
    assert {a.name for a in pb.actions} == {"pick-vkc", "place-vkc"}
    kind = pb.kind
    assert not kind.has_conditional_effects() and not kind.has_disjunctive_conditions()


def test_unknown_encoding_is_rejected():
    with pytest.raises(TaskSpecError, match="unknown domain encoding 'pddl'"):
        build_problem(rearrange(2), "pddl")
