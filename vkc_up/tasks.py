"""Our tasks through a planner: :func:`plan` builds a task's problem and solves it.

It sits beside :func:`vkc_up.run_task` in the public API rather than in :mod:`vkc_up.planners`,
because the planners take any unified-planning problem and know nothing of our tasks; this module is
where the task side (:mod:`vkc_up.scene`, :mod:`vkc_up.domains`) meets them.

Two routes: :func:`plan` builds a unified-planning ``Problem`` (UP's start-up costs seconds) and
solves it; :func:`plan_text` writes the task's encoding as PDDL text and solves it the way
``vkc-up solve`` solves files (Fast Downward's front end, LAPKT or Fast Downward, the plan checked on
an independent parse), with no UP import. ``vkc-up plan`` and the pipeline take the second unless
the planner string needs the first (:func:`needs_up`).
"""

from __future__ import annotations

import time
from dataclasses import replace

from vkc_up.errors import PlanningError
from vkc_up.planners.names import DEFAULT_PLANNER
from vkc_up.planners.result import PlanResult
from vkc_up.scene.spec import TaskSpec

__all__ = ["needs_up", "plan", "plan_text", "solve_pddl", "task_pddl"]


def _task(task_or_name, gen_kwargs) -> TaskSpec:
    from vkc_up.scene.generators import get_task

    if isinstance(task_or_name, TaskSpec):
        if gen_kwargs:
            raise PlanningError(f"plan(): {', '.join(gen_kwargs)} apply to generated tasks, not to a TaskSpec")
        return task_or_name
    return get_task(task_or_name, **gen_kwargs)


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
        **gen_kwargs: passed to :func:`vkc_up.scene.generators.get_task` (``objects``, ``seed``).

    Raises:
        PlanningError: generator arguments given with a :class:`~vkc_up.scene.TaskSpec`, or as
            :func:`vkc_up.planners.solve` raises.

    Example:
        >>> import vkc_up
        >>> res = vkc_up.plan("rearrange", objects=4, seed=1)
        >>> res.status, res.plan[0]          # doctest: +SKIP
        ('solved', '(pick-vkc ball_2 table_3 vkc)')
    """
    from vkc_up.domains import build_problem
    from vkc_up.planners import solve

    start = time.perf_counter()
    task = _task(task_or_name, gen_kwargs)
    problem = build_problem(task, encoding)
    build = time.perf_counter() - start
    return solve(problem, planner, timeout_s=timeout_s, domain=encoding, time_build_s=build)


def plan_text(task: TaskSpec, encoding: str = "vkc", planner: str = DEFAULT_PLANNER,
              timeout_s: float | None = None, time_build_s: float = 0.0) -> PlanResult:
    """Solve ``task`` in ``encoding`` through its PDDL text (the route of ``vkc-up solve``, no UP).

    ``time_build_s`` (time spent before this call, e.g. generating the task) is added to the build.

    Raises:
        PlanningError: as :func:`vkc_up.planners.pddl_files.solve_texts` raises.
    """
    start = time.perf_counter()
    text = task_pddl(task, encoding)
    return solve_pddl(text, encoding, planner, timeout_s, time_build_s + time.perf_counter() - start)


def task_pddl(task: TaskSpec, encoding: str = "vkc"):
    """The task's encoding as PDDL text (a :class:`~vkc_up.domains.lifted_pddl.PddlText`)."""
    from vkc_up.domains.encodings import build_model
    from vkc_up.domains.lifted_pddl import write_pddl

    return write_pddl(build_model(task, encoding))


def solve_pddl(text, encoding: str, planner: str = DEFAULT_PLANNER, timeout_s: float | None = None,
               time_build_s: float = 0.0) -> PlanResult:
    """Solve the PDDL ``text`` of :func:`task_pddl`: the result is labelled with ``encoding``, its plan
    is in the task's names (Fast Downward answers in lower case) and ``time_build_s`` counts the
    build before the files were read."""
    from vkc_up.planners.pddl_files import solve_texts

    res = solve_texts(text.domain, text.problem, planner, timeout_s=timeout_s)
    stats = replace(res.stats, time_build_s=res.stats.time_build_s + time_build_s,
                    time_total_s=res.stats.time_total_s + time_build_s)
    return replace(res, domain=encoding, plan=text.names.plan_in_model_names(res.plan), stats=stats)


def needs_up(planner: str) -> bool:
    """Whether ``planner`` needs the unified-planning route: a width-search ``grounder=`` option chooses
    between the groundings of a UP problem, while the PDDL route always grounds with Fast Downward's
    front end."""
    from vkc_up.planners.names import WIDTH_SEARCH_VARIANTS

    head, _, options = planner.strip().partition(":")
    keys = {item.split("=", 1)[0].strip() for item in options.split(",")}
    return head in WIDTH_SEARCH_VARIANTS and "grounder" in keys
