"""One entry point for every task planner: :func:`solve` a unified-planning problem.

Planner strings: ``fd``, ``fd:PRESET``, ``fd:'SEARCH'`` go to :mod:`vkc_up.planners.fast_downward`; a
string whose head (before ``:``) is ``iws``, ``siw`` or ``bfws`` goes to
:mod:`vkc_up.planners.width_search` (LAPKT), imported only when asked for.
"""

from __future__ import annotations

from vkc_up.errors import PlanningError
from vkc_up.planners.names import DEFAULT_PLANNER, WIDTH_SEARCH_VARIANTS
from vkc_up.planners.result import PlanResult

__all__ = ["DEFAULT_PLANNER", "prestart", "solve"]


def check_timeout(timeout_s: float | None) -> None:
    """Raise PlanningError unless ``timeout_s`` is None or a finite number of seconds > 0."""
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
    check_timeout(timeout_s)
    head = planner.strip().split(":", 1)[0]
    if head == "fd":
        from vkc_up.planners import fast_downward

        return fast_downward.solve(problem, planner, timeout_s=timeout_s, domain=domain,
                                   time_build_s=time_build_s)
    if head in WIDTH_SEARCH_VARIANTS:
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
                        f"{', '.join(WIDTH_SEARCH_VARIANTS)}")



def prestart(planner: str = DEFAULT_PLANNER) -> None:
    """Start what a later :func:`solve` with ``planner`` will need that can boot on its own -- the
    LAPKT worker process of the width-search planners -- so that it starts while the caller builds
    its problem (a command line pays unified-planning's import meanwhile). Nothing for Fast Downward,
    an unknown planner or a missing LAPKT; never raises for a bad planner string (:func:`solve` does).
    """
    if not isinstance(planner, str):
        return
    if planner.strip().split(":", 1)[0] in WIDTH_SEARCH_VARIANTS:
        try:
            from vkc_up.planners import width_search
        except ModuleNotFoundError:
            return
        width_search.prestart(planner)
