"""Plan validation for unified-planning problems: our simulator on the user's problem
(:mod:`vkc_up.planners.up_check`), or unified-planning's sequential plan validator where the simulator
does not cover the problem."""

from __future__ import annotations

import time

from vkc_up.errors import PlanningError


def validate_plan(problem, up_plan) -> float:
    """Check ``up_plan`` against ``problem`` by replaying it on the problem's own expressions.

    Every precondition of every action holds when it is applied, conditional and ``forall`` effects
    are applied as PDDL defines them, and the goal holds at the end. Classical problems with Boolean
    fluents are replayed by :class:`~vkc_up.planners.up_check.PlanSimulator`; any other problem by
    UP's ``SequentialPlanValidator``. Neither reads the compiled or grounded task a planner searched.

    Args:
        problem: a :class:`unified_planning.model.Problem`.
        up_plan: a :class:`unified_planning.plans.SequentialPlan` of that problem.

    Returns:
        The seconds the validation took.

    Raises:
        PlanningError: if the plan is rejected; the message names the failing step and condition (or
            the goal).
    """
    from vkc_up.planners.up_check import PlanSimulator, Unsupported

    start = time.perf_counter()
    try:
        PlanSimulator(problem).check(up_plan)
    except Unsupported:
        return _validate_with_up(problem, up_plan, start)
    except PlanningError as err:
        raise PlanningError(f"the plan for {problem.name!r} is invalid: {err}") from None
    except Exception as err:  # not a plan of this problem (text, another problem's objects): one error
        raise PlanningError(f"plan validation of problem {problem.name!r} failed: {err}") from None
    return time.perf_counter() - start


def _validate_with_up(problem, up_plan, start: float) -> float:
    """UP's ``SequentialPlanValidator``; returns the seconds since ``start``."""
    from unified_planning.engines.plan_validator import SequentialPlanValidator

    validator = SequentialPlanValidator()
    try:
        result = validator.validate(problem, up_plan)
    except Exception as err:  # UP raises usage errors for plans of another problem, unsupported kinds
        raise PlanningError(f"plan validation of problem {problem.name!r} failed: {err}") from None
    elapsed = time.perf_counter() - start
    if not result:
        why = " ".join(m.message for m in (result.log_messages or []) if m.message).strip()
        raise PlanningError(f"UP's plan validator rejects the plan for {problem.name!r}: "
                            f"{why or result.reason}")
    return elapsed
