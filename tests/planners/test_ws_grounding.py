"""The lifted relaxed-reachability grounder against Fast Downward's translator, and the UP front end."""

from pathlib import Path

import pytest
from unified_planning.io import PDDLReader
from unified_planning.model import Fluent, InstantaneousAction, Object, Problem
from unified_planning.shortcuts import BoolType, IntType, UserType

from vkc_up.domains import build_problem
from vkc_up.scene.generators import arena, door, drawer, rearrange
from vkc_up.errors import PlanningError
from vkc_up.planners.grounding import fd_reachable_actions, ground, ground_lifted, read_problem

DATA = Path(__file__).parent / "data"

TASKS = {
    "rearrange_m2": lambda: rearrange(2, seed=0),
    "rearrange_m5": lambda: rearrange(5, seed=7),
    "drawer": drawer,
    "door": door,
    "arena": arena,
}


def _fd_action_names(problem) -> set[str]:
    writer, actions, _ = fd_reachable_actions(problem)
    names = set()
    for act in actions:
        parts = act.name.strip("()").split()
        names.add("(" + " ".join(writer.get_item_named(p).name for p in parts) + ")")
    return names


@pytest.mark.parametrize("encoding", ["vkc", "conventional"])
@pytest.mark.parametrize("task", sorted(TASKS))
def test_lifted_grounder_matches_fast_downward(task, encoding):
    problem = build_problem(TASKS[task](), encoding)
    lifted = read_problem(problem)
    fd_names = _fd_action_names(lifted.problem)
    exact = {a.name for a in ground_lifted(lifted, fd_compatible=True).actions}
    assert exact == fd_names
    # the default also prunes on static negative preconditions while exploring: a subset, never
    # losing an action that can ever be applied (every FD action it drops needs an impossible atom)
    tight = {a.name for a in ground_lifted(lifted).actions}
    assert tight <= fd_names
    assert len(tight) >= 1


def test_fd_grounder_path_gives_same_actions():
    problem = build_problem(rearrange(4, seed=1), "conventional")
    lifted, ours = ground(problem, "lifted")
    _, theirs = ground(lifted, "fd")
    assert sorted(a.name for a in ours.actions) == sorted(a.name for a in theirs.actions)
    assert sorted(ours.atoms) == sorted(theirs.atoms)


def test_adl_features_are_compiled_away():
    problem = PDDLReader().parse_problem(str(DATA / "features_domain.pddl"), str(DATA / "features_p1.pddl"))
    lifted, task = ground(problem)
    assert lifted.map_back, "quantifiers and disjunctions need UP's compilers"
    assert {a.name for a in task.actions} == _fd_action_names(lifted.problem)
    assert any(a.cond for a in task.actions), "the 'when' effects stay conditional until compile_strips"


def test_unknown_grounder_is_rejected():
    problem = build_problem(rearrange(2, seed=0), "vkc")
    with pytest.raises(PlanningError, match="unknown grounder 'magic'"):
        ground(problem, "magic")


def test_numeric_fluent_is_named_in_the_error():
    pb = Problem("numeric")
    Loc = UserType("loc")
    fuel = Fluent("fuel", IntType(0, 10))
    at = Fluent("at", BoolType(), l=Loc)
    pb.add_fluent(fuel, default_initial_value=3)
    pb.add_fluent(at, default_initial_value=False)
    a, b = Object("a", Loc), Object("b", Loc)
    pb.add_objects([a, b])
    go = InstantaneousAction("go", l=Loc)
    go.add_effect(at(go.parameter("l")), True)
    pb.add_action(go)
    pb.add_goal(at(b))
    with pytest.raises(PlanningError, match=r"fluent .fuel.*object-valued fluents only \(no numeric fluents\)"):
        read_problem(pb)


def test_goal_unreachable_in_relaxation_is_detected():
    problem = PDDLReader().parse_problem_string(
        (DATA / "vkc_domain.pddl").read_text(),
        "(define (problem stuck) (:domain rearrange-vkc) (:objects b - object t1 t2 - location v - chain)"
        " (:init (at b t1) (occupied t1)) (:goal (at b t2)))",  # nothing is free: pick never applies
    )
    _, task = ground(problem)
    assert not task.goal_reachable
