"""Task planners as unified-planning engines (LAPKT width search), Fast Downward presets, the result schema.

- :func:`solve` (problem, planner string) -> :class:`PlanResult` — dispatches ``fd...`` to
  :mod:`vkc_up.planners.fast_downward` and ``iws`` / ``siw`` / ``bfws`` to
  :mod:`vkc_up.planners.width_search`;
- :func:`validate_plan` — UP's sequential plan validator.
"""

from vkc_up.planners.dispatch import DEFAULT_PLANNER, solve
from vkc_up.planners.result import PlanResult, PlanStats
from vkc_up.planners.validate import validate_plan

__all__ = ["DEFAULT_PLANNER", "PlanResult", "PlanStats", "solve", "validate_plan"]
