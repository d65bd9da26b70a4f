"""Plan validation with unified-planning's sequential plan validator."""

from __future__ import annotations

import time

from vkc_up.errors import PlanningError


def validate_plan(problem, up_plan) -> float:
    """Check ``up_plan`` against ``problem`` with UP's ``SequentialPlanValidator``.

    The validator simulates the plan from the initial state (every precondition of every action holds
    when it is applied; conditional and ``forall`` effects are applied as PDDL defines them) and checks
    that the goal holds at the end.

    Args:
        problem: a :class:`unified_planning.model.Problem`.
        up_plan: a :class:`unified_planning.plans.SequentialPlan` of that problem.

    Returns:
        The seconds the validation took.

    Raises:
        PlanningError: if the validator rejects the plan; the message says which action or goal failed.
    """
    from unified_planning.engines.plan_validator import SequentialPlanValidator

    start = time.perf_counter()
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
