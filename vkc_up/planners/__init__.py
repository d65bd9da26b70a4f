"""Task planners as unified-planning engines (LAPKT width search), Fast Downward presets, the result schema.

- :func:`solve` (problem, planner string) -> :class:`PlanResult` — dispatches ``fd...`` to
  :mod:`vkc_up.planners.fast_downward` and ``iws`` / ``siw`` / ``bfws`` to
  :mod:`vkc_up.planners.width_search`;
- :func:`validate_plan` — UP's sequential plan validator;
- :func:`solve_files` (PDDL files, read with Fast Downward's semantics, plans checked on an independent
  parse) and :func:`read_pddl` (a UP problem of files, cross-checked against Fast Downward's reading).
"""

from vkc_up.planners.dispatch import DEFAULT_PLANNER, solve
from vkc_up.planners.pddl_files import read_pddl, solve_files
from vkc_up.planners.result import PlanResult, PlanStats
from vkc_up.planners.validate import validate_plan

__all__ = ["DEFAULT_PLANNER", "PlanResult", "PlanStats", "read_pddl", "solve", "solve_files", "validate_plan"]
