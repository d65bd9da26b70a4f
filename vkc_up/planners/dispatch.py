"""One entry point for every task planner, and :func:`plan` (build a task's problem and solve it).

Planner strings: ``fd``, ``fd:PRESET``, ``fd:'SEARCH'`` go to :mod:`vkc_up.planners.fast_downward`; a
string whose head (before ``:``) is ``iws``, ``siw`` or ``bfws`` goes to
:mod:`vkc_up.planners.width_search` (LAPKT), imported only when asked for.
"""

from __future__ import annotations

import time

from vkc_up.errors import PlanningError
from vkc_up.planners.result import PlanResult

#: The planner :func:`plan` and the CLI use when none is named, chosen by measurement (see
#: benchmarks/README.md): k-BFWS on LAPKT solved every rearrangement run of both encodings up to
#: m = 64 and is as fast as SIW on the VKC encoding, where SIW fails most conventional tasks at m = 16
#: and the paper's IW(1), IW(2), BrFS recipe stops scaling at m = 8.
DEFAULT_PLANNER = "bfws"
WIDTH_HEADS = ("iws", "siw", "bfws")


def _check_timeout(timeout_s: float | None) -> None:
    if timeout_s is not None and not (timeout_s > 0 and timeout_s != float("inf")):
        raise PlanningError(f"timeout must be a finite number of seconds > 0, got {timeout_s!r}")


def solve(problem, planner: str = DEFAULT_PLANNER, *, timeout_s: float | None = None, domain: str = "",
          time_build_s: float = 0.0) -> PlanResult:
    """Solve a unified-planning problem with the planner named by ``planner``.

    Args:
        problem: a :class:`unified_planning.model.Problem`.
        planner: ``fd``, ``fd:PRESET`` (``lama-first``, ``lazy-gbfs-ff``, ``astar-blind``,
            ``astar-lmcut``), ``fd:'SEARCH STRING'``, or ``iws`` / ``siw`` / ``bfws`` (LAPKT).
        timeout_s: wall-clock budget in seconds (None: no limit).
        domain: the label stored in the result.
        time_build_s: seconds spent building ``problem``, included in ``time_total_s``.

    Raises:
        PlanningError: unknown planner or preset, or a planner failing in a way that is not a status.

    Note:
        Not thread-safe: unified-planning shares expression walkers and caches per environment (two
        validations in two threads corrupt each other). Run concurrent solves in separate processes.
    """
    if not isinstance(planner, str) or not planner.strip():
        raise PlanningError(f"planner must be a non-empty string, got {planner!r}")
    _check_timeout(timeout_s)
    head = planner.strip().split(":", 1)[0]
    if head == "fd":
        from vkc_up.planners import fast_downward

        return fast_downward.solve(problem, planner, timeout_s=timeout_s, domain=domain,
                                   time_build_s=time_build_s)
    if head in WIDTH_HEADS:
        try:
            from vkc_up.planners import width_search
        except ModuleNotFoundError as err:
            if err.name != "vkc_up.planners.width_search":
                raise PlanningError(f"planner {planner!r} needs {err.name!r}, which is not installed") from None
            raise PlanningError(f"unknown planner {planner!r}: the LAPKT width-search engines "
                                f"(vkc_up.planners.width_search) are not available") from None
        return width_search.solve(problem, planner, timeout_s=timeout_s, domain=domain,
                                  time_build_s=time_build_s)
    raise PlanningError(f"unknown planner {planner!r}; expected fd, fd:PRESET, fd:'SEARCH STRING', "
                        f"{', '.join(WIDTH_HEADS)}")


def plan(task_or_name, encoding: str = "vkc", planner: str = DEFAULT_PLANNER,
         timeout_s: float | None = None, **gen_kwargs) -> PlanResult:
    """Build a task's planning problem and solve it.

    ``time_build_s`` covers generating/loading the task spec and building the UP problem.

    Args:
        task_or_name: a :class:`~vkc_up.scene.TaskSpec`, a task name (``rearrange``, ``drawer``,
            ``door``, ``arena``) or a path to a YAML spec.
        encoding: ``vkc`` or ``conventional``.
        planner: see :func:`solve`.
        timeout_s: planner budget in seconds.
        **gen_kwargs: passed to :func:`vkc_up.domains.get_task` (``objects``, ``seed``).

    Example:
        >>> import vkc_up
        >>> res = vkc_up.plan("rearrange", objects=4, seed=1)
        >>> res.status, res.plan[0]          # doctest: +SKIP
        ('solved', '(pick-vkc ball_2 table_3 vkc)')
    """
    from vkc_up.domains import build_problem, get_task
    from vkc_up.scene.spec import TaskSpec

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
