"""Domain building: the arena VKC plan, the plain rearrangement domain, bad encodings.

(Every generator solving in both encodings is tested in test_dom_equivalence.py.)
"""

import pytest

from vkc_up.domains import build_problem
from vkc_up.scene.generators import get_task, rearrange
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


def _plan(problem, lines):
    from unified_planning.io import PDDLReader

    return PDDLReader().parse_plan_string(problem, "\n".join(lines))


def test_validator_rejects_physically_wrong_arena_plans():
    from vkc_up.errors import PlanningError
    from vkc_up.planners.validate import validate_plan

    pb = build_problem(get_task("arena"), "vkc")
    # the cube under the table cannot be reached by the bare hand
    with pytest.raises(PlanningError, match=r"step 1 \(pick-vkc marker0 "):
        validate_plan(pb, _plan(pb, ["(pick-vkc marker0 loc_under_table0 vkc)"]))
    # a cube held through the stick cannot be lifted into the cabinet, even an open one
    with pytest.raises(PlanningError, match=r"step 5 \(place-vkc marker0 loc_cabinet_room vkc\)"):
        validate_plan(pb, _plan(pb, [
            "(pick-vkc cabinet0 cabinet0_closed vkc)", "(place-vkc cabinet0 cabinet0_opened vkc)",
            "(pick-vkc stick0 loc_on_table1 vkc)", "(pick-vkc marker0 loc_under_table0 vkc)",
            "(place-vkc marker0 loc_cabinet_room vkc)"]))
    # the cabinet's inside is not accessible while the door is closed
    with pytest.raises(PlanningError, match=r"Accessible\(loc_cabinet_room\)"):
        validate_plan(pb, _plan(pb, [
            "(pick-vkc stick0 loc_on_table1 vkc)", "(pick-vkc marker0 loc_under_table0 vkc)",
            "(place-vkc marker0 loc_on_ground vkc)", "(place-vkc stick0 loc_on_table1 vkc)",
            "(pick-vkc marker0 loc_on_ground vkc)", "(place-vkc marker0 loc_cabinet_room vkc)"]))


def test_goto_vkc_for_named_robot_configurations():
    from vkc_up.scene import TaskSpec

    d = rearrange(2, seed=0).to_dict()
    d["robot"]["configs"] = {"home": {"base": [0.0, 0.0, 0.0]}}
    d["goal_robot"] = "home"
    task = TaskSpec.from_dict(d)
    pb = build_problem(task, "vkc")
    assert {a.name for a in pb.actions} == {"pick-vkc", "place-vkc", "goto-vkc"}
    res = solve(pb, "fd")
    assert res.status == "solved" and "(goto-vkc vkc start home)" in res.plan
    with pytest.raises(TaskSpecError, match="goal robot configuration"):
        build_problem(task, "conventional")


def test_arena_features_are_the_documented_ones():
    vkc = build_problem(get_task("arena"), "vkc").kind
    conv = build_problem(get_task("arena"), "conventional").kind
    for kind in (vkc, conv):
        assert kind.has_conditional_effects() and kind.has_forall_effects()
        assert kind.has_disjunctive_conditions() and kind.has_negative_conditions()
        assert not kind.has_existential_conditions() and not kind.has_universal_conditions()
    assert conv.has_equalities() and not vkc.has_equalities()
