"""The LAPKT engines on unified-planning's own example suite, used as a UP user would use them.

The suite is read from the installed UP (``unified_planning.test.examples.get_example_problems()``), so a
new UP release with more examples is covered without editing this file. For each engine and example:
``supports(problem.kind)`` decides whether it is run; a supported example gets a result, never an
exception; a plan passes UP's own validator; a solvable example is solved by the engines of :data:`MUST_SOLVE`
(``iws`` with its breadth-first fallback, ``bfws``) and never called unsolvable by any; an unsolvable one
is never solved. Where Fast Downward solves an example, ``bfws`` supports and solves it too, unless the
example uses a feature listed in :data:`NOT_CLAIMED` (with the reason the engines do not claim it).
"""

import pytest
import unified_planning.shortcuts as ups
from unified_planning.engines import PlanGenerationResultStatus as Status
from unified_planning.engines import ValidationResultStatus
from unified_planning.test.examples import get_example_problems

import vkc_up  # noqa: F401  (registers the engines)

ups.get_environment().credits_stream = None

EXAMPLES = get_example_problems()
ENGINES = ("iws", "siw", "bfws")
#: Engines that must solve every solvable supported example: ``iws`` ends with a breadth-first search
#: (complete), and ``bfws`` is held to Fast Downward's coverage of the suite (the default planner).
#: ``siw`` is incomplete by design and may report that it found none.
MUST_SOLVE = ("iws", "bfws")
TIMEOUT_S = 30.0  # per solve; the supported examples have at most a few dozen ground actions

#: Problem-kind features Fast Downward accepts and the LAPKT engines do not claim, with the reason.
NOT_CLAIMED = {
    "ACTIONS_COST": "the width-search engines do not minimise action costs, so they do not claim the metric",
    "INT_NUMBERS_IN_ACTIONS_COST": "action costs (see ACTIONS_COST)",
    "REAL_NUMBERS_IN_ACTIONS_COST": "action costs (see ACTIONS_COST)",
    "STATIC_FLUENTS_IN_ACTIONS_COST": "action costs (see ACTIONS_COST)",
    "FLUENTS_IN_ACTIONS_COST": "action costs (see ACTIONS_COST)",
    "FLUENTS_IN_BOOLEAN_ASSIGNMENTS": "the grounder reads assignments of constants only (true / false)",
    "STATIC_FLUENTS_IN_BOOLEAN_ASSIGNMENTS": "the grounder reads assignments of constants only (true / false)",
}


def _engine_class(name):
    return ups.get_environment().factory.engine(name)


def _supported(engine):
    cls = _engine_class(engine)
    return [name for name, ex in EXAMPLES.items() if cls.supports(ex.problem.kind)]


CASES = [(engine, name) for engine in ENGINES for name in _supported(engine)]


def _check_plan(problem, plan):
    with ups.PlanValidator(problem_kind=problem.kind, plan_kind=plan.kind) as validator:
        res = validator.validate(problem, plan)
    assert res.status == ValidationResultStatus.VALID, res.reason


def test_the_suite_has_supported_examples_for_every_engine():
    for engine in ENGINES:
        assert len(_supported(engine)) >= 19, engine


@pytest.mark.parametrize("engine, name", CASES, ids=[f"{e}-{n}" for e, n in CASES])
def test_supported_examples_get_an_honest_result_and_a_valid_plan(engine, name):
    example = EXAMPLES[name]
    problem = example.problem
    with ups.OneshotPlanner(name=engine) as planner:
        result = planner.solve(problem, timeout=TIMEOUT_S)  # raises nothing on a supported problem
    assert result.engine_name == engine
    assert result.status != Status.INTERNAL_ERROR, result.log_messages
    if example.solvable:
        assert result.status != Status.UNSOLVABLE_PROVEN
        if engine in MUST_SOLVE:
            assert result.status == Status.SOLVED_SATISFICING, result.log_messages
    else:
        assert result.status in (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY)
    if result.status == Status.SOLVED_SATISFICING:
        _check_plan(problem, result.plan)
        assert int(result.metrics["plan_length"]) == len(result.plan.actions)


FD_CASES = [name for name, ex in EXAMPLES.items() if _engine_class("fast-downward").supports(ex.problem.kind)]


@pytest.mark.slow
@pytest.mark.parametrize("name", FD_CASES)
def test_bfws_solves_what_fast_downward_solves(name):
    problem = EXAMPLES[name].problem
    with ups.OneshotPlanner(name="fast-downward") as planner:
        fd = planner.solve(problem, timeout=TIMEOUT_S)
    if fd.status not in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY):
        pytest.skip(f"Fast Downward does not solve {name} ({fd.status.name})")
    if not _engine_class("bfws").supports(problem.kind):
        unclaimed = sorted(set(problem.kind.features) & set(NOT_CLAIMED))
        assert unclaimed, f"bfws does not claim {name}, which Fast Downward solves, and no reason is listed"
        return
    with ups.OneshotPlanner(name="bfws") as planner:
        ours = planner.solve(problem, timeout=TIMEOUT_S)
    assert ours.status == Status.SOLVED_SATISFICING, ours.log_messages
    _check_plan(problem, ours.plan)


def test_a_failure_inside_the_engine_is_an_internal_error_result():
    # a problem the engine supports, solved with skip_checks and a time limit solve() rejects: the
    # PlanningError becomes a result with a log message instead of an exception through solve()
    problem = EXAMPLES["basic"].problem
    with ups.OneshotPlanner(name="bfws") as planner:
        planner.skip_checks = True
        result = planner.solve(problem, timeout=-1.0)
    assert result.status == Status.INTERNAL_ERROR
    assert result.plan is None
    assert any("time limit must be a finite number" in m.message for m in result.log_messages)


def _combination(variant):
    """A small problem with one combination of the claimed features (see ``supported_kind``)."""
    T = ups.UserType("T")
    S = ups.UserType("S", T)
    f, g = ups.Fluent("f", ups.BoolType(), x=T), ups.Fluent("g", ups.BoolType(), x=T)
    h = ups.Fluent("h", ups.BoolType())
    pb = ups.Problem(f"combination-{variant}")
    for fl in (f, g, h):
        pb.add_fluent(fl, default_initial_value=False)
    objs = [ups.Object(f"o{i}", S if i % 2 else T) for i in range(3)]
    pb.add_objects(objs)
    act = ups.InstantaneousAction("a", x=T)
    (x,) = act.parameters
    y = ups.Variable("y", T)
    if variant == "disjunctive effect condition":
        act.add_precondition(ups.Not(f(x)))
        act.add_effect(f(x), True)
        act.add_effect(h, True, condition=ups.Or(g(x), f(objs[0])))
        pb.add_goal(h)
    elif variant == "existential effect condition":
        act.add_precondition(ups.Not(f(x)))
        act.add_effect(f(x), True)
        act.add_effect(h, True, condition=ups.Exists(f(y), y))
        pb.add_goal(h)
    elif variant == "forall effect with a disjunctive condition":
        act.add_effect(g(y), True, condition=ups.Or(ups.Equals(y, x), f(y)), forall=[y])
        pb.add_goal(ups.And(g(objs[0]), g(objs[1])))
    elif variant == "universal goal":
        act.add_effect(f(x), True)
        pb.add_goal(ups.Forall(f(y), y))
    elif variant == "disjunctive goal with an existential":
        act.add_effect(f(x), True)
        pb.add_goal(ups.Or(ups.And(f(objs[0]), ups.Not(f(objs[1]))), ups.Exists(ups.And(g(y), f(y)), y)))
    elif variant == "implication and equivalence":
        act.add_precondition(ups.Implies(f(x), g(x)))
        act.add_precondition(ups.Iff(h, h))
        act.add_effect(f(x), True)
        pb.add_goal(f(objs[2]))
    elif variant == "object-valued fluent as an argument":
        at = ups.Fluent("at", T)  # nullary, object-valued
        pb.add_fluent(at, default_initial_value=objs[0])
        act.add_precondition(ups.Not(ups.Equals(at(), x)))
        act.add_precondition(ups.Not(f(at())))  # f is never true: a(o1), a(o2) is a plan
        act.add_effect(at(), x)
        act.add_effect(g(x), True)
        pb.add_goal(ups.And(g(objs[1]), g(objs[2])))
    pb.add_action(act)
    return pb


COMBINATIONS = ["disjunctive effect condition", "existential effect condition",
                "forall effect with a disjunctive condition", "universal goal",
                "disjunctive goal with an existential", "implication and equivalence",
                "object-valued fluent as an argument"]


@pytest.mark.parametrize("variant", COMBINATIONS)
@pytest.mark.parametrize("engine", ENGINES)
def test_claimed_feature_combinations_compile_and_solve(engine, variant):
    problem = _combination(variant)
    assert _engine_class(engine).supports(problem.kind)
    with ups.OneshotPlanner(name=engine) as planner:
        result = planner.solve(problem, timeout=TIMEOUT_S)
    assert result.status == Status.SOLVED_SATISFICING, result.log_messages
    _check_plan(problem, result.plan)


def test_assigning_a_fluent_value_is_not_claimed():
    # the grounder reads assignments of constants only (see NOT_CLAIMED)
    T = ups.UserType("T")
    f, g = ups.Fluent("f", ups.BoolType(), x=T), ups.Fluent("g", ups.BoolType(), x=T)
    pb = ups.Problem("fluent-value-assignment")
    pb.add_fluent(f, default_initial_value=False)
    pb.add_fluent(g, default_initial_value=True)
    pb.add_object(ups.Object("o", T))
    act = ups.InstantaneousAction("copy", x=T)
    (x,) = act.parameters
    act.add_effect(f(x), g(x))
    pb.add_action(act)
    pb.add_goal(f(pb.object("o")))
    assert "FLUENTS_IN_BOOLEAN_ASSIGNMENTS" in pb.kind.features
    assert not any(_engine_class(engine).supports(pb.kind) for engine in ENGINES)
