"""Our tasks through a planner: :func:`plan` builds a task's problem and solves it.

It sits beside :func:`vkc_up.run_task` in the public API rather than in :mod:`vkc_up.planners`,
because the planners take any unified-planning problem and know nothing of our tasks; this module is
where the task side (:mod:`vkc_up.scene`, :mod:`vkc_up.domains`) meets them.
"""

from __future__ import annotations

import time

from vkc_up.domains import build_problem, get_task
from vkc_up.errors import PlanningError
from vkc_up.planners import DEFAULT_PLANNER, PlanResult, solve
from vkc_up.scene.spec import TaskSpec

__all__ = ["plan"]


def plan(task_or_name, encoding: str = "vkc", planner: str = DEFAULT_PLANNER,
         timeout_s: float | None = None, **gen_kwargs) -> PlanResult:
    """Build a task's planning problem and solve it.

    ``time_build_s`` covers generating/loading the task spec and building the UP problem.

    Args:
        task_or_name: a :class:`~vkc_up.scene.TaskSpec`, a task name (``rearrange``, ``drawer``,
            ``door``, ``arena``) or a path to a YAML spec.
        encoding: ``vkc`` or ``conventional``.
        planner: see :func:`vkc_up.planners.solve`.
        timeout_s: planner budget in seconds.
        **gen_kwargs: passed to :func:`vkc_up.domains.get_task` (``objects``, ``seed``).

    Raises:
        PlanningError: generator arguments given with a :class:`~vkc_up.scene.TaskSpec`, or as
            :func:`vkc_up.planners.solve` raises.

    Example:
        >>> import vkc_up
        >>> res = vkc_up.plan("rearrange", objects=4, seed=1)
        >>> res.status, res.plan[0]          # doctest: +SKIP
        ('solved', '(pick-vkc ball_2 table_3 vkc)')
    """
    start = time.perf_counter()
    if isinstance(task_or_name, TaskSpec):
        if gen_kwargs:
            raise PlanningError(f"plan(): {', '.join(gen_kwargs)} apply to generated tasks, not to a TaskSpec")
        task = task_or_name
    else:
        task = get_task(task_or_name, **gen_kwargs)
    problem = build_problem(task, encoding)
    build = time.perf_counter() - start
    return solve(problem, planner, timeout_s=timeout_s, domain=encoding, time_build_s=build)
