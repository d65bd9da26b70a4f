"""The UP-route plan simulator, step by step on hand-written plans (no planner, no UP validator run).

The features problem uses every construct the simulator evaluates (equality, ``or``, ``imply``,
``exists``, ``forall``, conditional and ``forall`` effects); each corrupted plan fails at a known step
with the exact message, and a few small problems built in code pin PDDL's effect semantics, default
initial values and the hand-over to UP's validator for numeric problems.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from unified_planning.io import PDDLReader
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import (And, BoolType, Fluent, Iff, Implies, InstantaneousAction, IntType, Not, Object,
                                        Problem, UserType, Variable)

from vkc_up.errors import PlanningError
from vkc_up.planners.up_check import PlanSimulator
from vkc_up.planners.validate import validate_plan

DATA = Path(__file__).parent / "data"
GOOD = ["move r1 r2", "pick box r2", "move r2 r3", "drop box r3", "pick key r3", "move r3 r2", "sweep r2",
        "move r2 r1", "drop key r1"]


@pytest.fixture(scope="module")
def features():
    return PDDLReader().parse_problem(str(DATA / "features_domain.pddl"), str(DATA / "features_p1.pddl"))


def _plan(problem, steps) -> SequentialPlan:
    acts = []
    for step in steps:
        name, *args = step.split()
        acts.append(ActionInstance(problem.action(name), [problem.object(a) for a in args]))
    return SequentialPlan(acts, problem.environment)


def _error(problem, steps) -> str:
    with pytest.raises(PlanningError) as info:
        PlanSimulator(problem).check(_plan(problem, steps))
    return str(info.value)


def test_a_valid_plan_passes(features):
    PlanSimulator(features).check(_plan(features, GOOD))
    assert validate_plan(features, _plan(features, GOOD)) >= 0


@pytest.mark.parametrize("steps, message", [
    (["move r1 r1"], "step 1 (move r1 r1): precondition (not (r1 == r1)) does not hold"),
    (["move r1 r3"], "step 1 (move r1 r3): precondition (connected(r1, r3) or connected(r3, r1)) does not hold"),
    (["move r1 r2", "move r2 r3", "move r3 r2", "move r2 r1", "pick box r1"],
     "step 5 (pick box r1): precondition in(box, r1) does not hold"),
    (GOOD[:3] + ["pick key r3"], "step 4 (pick key r3): precondition (not Exists (item j) carrying(j)) does not hold"),
    (["move r1 r2", "sweep r2"], "step 2 (sweep r2): precondition Forall (item i) (not in(i, r2)) does not hold"),
    (GOOD[:-1], "after the last step (8 steps): goal in(key, r1) does not hold"),
    (GOOD[:6] + ["move r2 r1", "drop key r1"], "after the last step (8 steps): goal clean(r2) does not hold"),
    (["drop box r1"], "step 1 (drop box r1): precondition carrying(box) does not hold"),
])
def test_each_failing_step_is_named_with_its_condition(features, steps, message):
    assert _error(features, steps) == message


def test_effects_move_the_robot_and_light_the_room(features):
    """``move`` deletes at-robot(from): moving on from the old room fails."""
    assert _error(features, ["move r1 r2", "move r1 r2"]) == \
        "step 2 (move r1 r2): precondition at-robot(r1) does not hold"
    # sweep's forall effect is conditional on carrying: clean(r2) is set either way
    PlanSimulator(features).check(_plan(features, GOOD))


def _toggle_problem(default: bool):
    """One object type, a fluent ``on`` (default ``default``), actions that add / delete it."""
    thing = UserType("thing")
    on = Fluent("on", BoolType(), t=thing)
    a, b = Object("a", thing), Object("b", thing)
    problem = Problem("toggle")
    problem.add_fluent(on, default_initial_value=default)
    problem.add_objects([a, b])
    flip = InstantaneousAction("flip", t=thing)  # deletes and adds one atom: PDDL keeps the add
    flip.add_effect(on(flip.parameter("t")), False)
    flip.add_effect(on(flip.parameter("t")), True)
    off = InstantaneousAction("off", t=thing)
    off.add_precondition(on(off.parameter("t")))
    off.add_effect(on(off.parameter("t")), False)
    problem.add_actions([flip, off])
    return problem, a, b, on


def test_deletes_come_before_adds_and_defaults_fill_the_initial_state():
    problem, a, b, on = _toggle_problem(default=True)
    problem.set_initial_value(on(b), False)
    problem.add_goal(on(a))
    sim = PlanSimulator(problem)
    assert sim.init == frozenset({("on", "a")})
    steps = lambda *names: SequentialPlan([ActionInstance(problem.action(n), [o]) for n, o in names])  # noqa: E731
    sim.check(steps(("flip", a)))
    sim.check(steps(("flip", b), ("off", b)))  # flip made on(b) true
    with pytest.raises(PlanningError, match=r"^step 1 \(off b\): precondition on\(b\) does not hold$"):
        sim.check(steps(("off", b)))
    with pytest.raises(PlanningError, match=r"^after the last step \(1 steps\): goal on\(a\) does not hold$"):
        sim.check(steps(("off", a)))
    cold, *_ = _toggle_problem(default=False)
    assert PlanSimulator(cold).init == frozenset()


def test_an_action_of_another_problem_is_named():
    problem, a, _, on = _toggle_problem(default=False)
    other, oa, _, other_on = _toggle_problem(default=False)
    alien = other.action("flip")  # the same name, another body (an action equal to ours is accepted)
    alien.add_precondition(other_on(alien.parameter("t")))
    plan = SequentialPlan([ActionInstance(alien, [oa])])
    with pytest.raises(PlanningError, match=r"^step 1 \(flip a\): flip is not an action of the problem$"):
        PlanSimulator(problem).check(plan)
    PlanSimulator(problem).check(SequentialPlan([ActionInstance(problem.action("flip"), [a])]))


def test_numeric_problems_go_to_ups_validator():
    problem, a, _, on = _toggle_problem(default=False)
    count = Fluent("count", IntType())
    problem.add_fluent(count, default_initial_value=0)
    problem.action("flip").add_increase_effect(count, 1)
    problem.add_goal(on(a))
    good = SequentialPlan([ActionInstance(problem.action("flip"), [a])])
    start = time.perf_counter()
    seconds = validate_plan(problem, good)
    assert 0 <= seconds <= time.perf_counter() - start  # the time it took, not a clock reading
    rejects = "UP's plan validator rejects the plan for 'toggle': "
    with pytest.raises(PlanningError) as info:
        validate_plan(problem, SequentialPlan([]))
    assert str(info.value) == rejects + "Goals [on(a)] are not satisfied by the plan."
    with pytest.raises(PlanningError) as info:
        validate_plan(problem, SequentialPlan([ActionInstance(problem.action("off"), [a])]))
    assert str(info.value) == rejects + "Preconditions [on(a)] of 1-th action instance off(a) are not satisfied."
    with pytest.raises(PlanningError) as info:  # UP's validator itself raises: one error naming the problem
        validate_plan(problem, "not a plan")
    assert str(info.value).startswith("plan validation of problem 'toggle' failed: ")


def test_implication_equivalence_and_nested_conjunctions():
    problem, a, b, on = _toggle_problem(default=False)
    thing = problem.user_type("thing")
    need = InstantaneousAction("need", t=thing)
    need.add_precondition(Implies(on(a), on(need.parameter("t"))))
    same = InstantaneousAction("same", t=thing, u=thing)
    same.add_precondition(Iff(on(same.parameter("u")), on(same.parameter("t"))))
    pair = InstantaneousAction("pair", t=thing)
    pair.add_precondition(And(on(a), And(on(pair.parameter("t")), on(a))))
    reset = InstantaneousAction("reset")  # no parameters
    reset.add_precondition(And(on(a), And(on(b), Not(on(a)))))
    problem.add_actions([need, same, pair, reset])
    sim = PlanSimulator(problem)

    def run(*steps):
        acts = [ActionInstance(problem.action(n), [o] if o is not None else []) for n, o in steps]
        sim.check(SequentialPlan(acts))

    def same(*first):
        sim.check(SequentialPlan([ActionInstance(problem.action("flip"), [o]) for o in first]
                                 + [ActionInstance(same_, [a, b])]))

    same_ = problem.action("same")
    run(("need", b))  # on(a) false: the implication holds
    same()  # both sides false
    same(a, b)
    run(("flip", a), ("need", a))
    with pytest.raises(PlanningError, match=r"^step 2 \(same a b\): precondition \(on\(b\) iff on\(a\)\) does not hold$"):
        same(a)
    with pytest.raises(PlanningError, match=r"^step 2 \(pair b\): precondition on\(b\) does not hold$"):
        run(("flip", a), ("pair", b))
    with pytest.raises(PlanningError, match=r"^step 2 \(need b\): precondition \(on\(a\) implies on\(b\)\) does not hold$"):
        run(("flip", a), ("need", b))
    with pytest.raises(PlanningError, match=r"^step 2 \(reset\): precondition on\(b\) does not hold$"):
        run(("flip", a), ("reset", None))
    run(("flip", b), ("need", b))
    goal, ga, gb, gon = _toggle_problem(default=False)
    goal.add_goal(And(gon(ga), And(gon(gb), gon(ga))))
    with pytest.raises(PlanningError, match=r"^after the last step \(1 steps\): goal on\(b\) does not hold$"):
        PlanSimulator(goal).check(SequentialPlan([ActionInstance(goal.action("flip"), [ga])]))


def test_conditional_and_forall_effects():
    problem, a, b, on = _toggle_problem(default=False)
    thing = problem.user_type("thing")
    copy = InstantaneousAction("copy", t=thing)  # on(t) becomes true only where on(a) holds
    copy.add_effect(on(copy.parameter("t")), True, condition=on(a))
    x = Variable("x", thing)
    fill = InstantaneousAction("fill")  # every thing that is off is switched on
    fill.add_effect(on(x), True, condition=Not(on(x)), forall=[x])
    problem.add_actions([copy, fill])
    sim = PlanSimulator(problem)

    def run(*steps):
        sim.check(SequentialPlan([ActionInstance(problem.action(n), [o] if o is not None else []) for n, o in steps]))

    run(("flip", a), ("copy", b), ("off", b))
    with pytest.raises(PlanningError, match=r"^step 2 \(off b\): precondition on\(b\) does not hold$"):
        run(("copy", b), ("off", b))
    run(("flip", a), ("fill", None), ("off", b), ("off", a))  # a already on: its condition fails, b's holds


def test_actions_are_matched_by_identity_then_by_body():
    problem, a, _, _ = _toggle_problem(default=False)
    twin, ta, _, _ = _toggle_problem(default=False)
    PlanSimulator(problem).check(SequentialPlan([ActionInstance(twin.action("flip"), [ta])]))  # an equal action
    thing = problem.user_type("thing")
    zap = InstantaneousAction("zap", t=thing)
    with pytest.raises(PlanningError, match=r"^step 1 \(zap a\): zap is not an action of the problem$"):
        PlanSimulator(problem).check(SequentialPlan([ActionInstance(zap, [a])]))
