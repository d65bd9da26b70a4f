"""``vkc-up plan``: build a task's planning problem in one encoding and solve it.

Examples::

    vkc-up plan --task rearrange --objects 8
    vkc-up plan --task arena --domain vkc --planner fd:lazy-gbfs-ff
    vkc-up plan --task rearrange --objects 12 --seed 3 --domain conventional --planner "fd:'astar(lmcut())'"
    vkc-up plan --task my_task.yaml --json

The task's encoding is written as PDDL text (:mod:`vkc_up.domains.lifted_pddl`) and solved on the
route of ``vkc-up solve`` -- Fast Downward's front end, LAPKT or Fast Downward, the plan checked on an
independent parse of the text -- so that no unified-planning ``Problem`` is built: UP's start-up costs
seconds. A width-search planner string with a ``grounder=`` option takes the UP route instead
(:func:`~vkc_up.domains.build_problem`, :func:`~vkc_up.planners.solve`), where that option applies.

Exit status: 0 solved; 1 not solved (``unsolvable``, ``not_found``, ``timeout`` or ``error``, printed as the status);
2 bad input (a one-line message).
"""

from __future__ import annotations

import argparse

from vkc_up.commands._common import emit_json, positive_int, seed_int, timeout_seconds

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "plan a task (rearrange, drawer, door, arena or a YAML spec)"

_TASK_HELP = "rearrange, drawer, door, arena, or a task spec PATH.yaml"


def add_task_arguments(parser: argparse.ArgumentParser) -> None:
    """``--task``, ``--objects``, ``--seed``, ``--domain`` (shared with ``vkc-up export``)."""
    parser.add_argument("--task", required=True, metavar="TASK", help=_TASK_HELP)
    parser.add_argument("--objects", type=positive_int, default=None, metavar="M",
                        help="number of objects (rearrange only; default 8)")
    parser.add_argument("--seed", type=seed_int, default=0, metavar="S",
                        help="random seed of the task generator (rearrange; default 0)")
    parser.add_argument("--domain", choices=("vkc", "conventional"), default="vkc",
                        help="the encoding (default vkc)")


def task_from_args(args: argparse.Namespace):
    """The :class:`~vkc_up.scene.TaskSpec` the task arguments name."""
    from vkc_up.scene.generators import get_task

    return get_task(args.task, objects=args.objects, seed=args.seed)


def format_result(res, task_name: str, header: str | None = None) -> str:
    """A readable summary of a :class:`~vkc_up.planners.PlanResult` (``header`` replaces the first
    line's ``task NAME (ENCODING encoding)``)."""
    s = res.stats
    head = header if header is not None else f"task {task_name} ({res.domain} encoding)"
    lines = [f"{head}, planner {res.planner}: {res.status}"]
    if res.message:
        lines.append(f"  {res.message}")
    if res.solved:
        lines.append(f"plan ({len(res.plan)} action{'s' if len(res.plan) != 1 else ''}):")
        width = len(str(len(res.plan)))
        lines += [f"  {i:>{width}}. {a}" for i, a in enumerate(res.plan, 1)]

    def num(v):
        return "n/a" if v is None else str(v)

    lines.append(f"plan length {num(s.plan_length)}; nodes generated {num(s.nodes_generated)}, "
                 f"expanded {num(s.nodes_expanded)}")
    fd_search = s.extra.get("fd_search_s")
    inner = f" of which Fast Downward's search {fd_search:.3f}" if fd_search is not None else ""
    lines.append(f"time {s.time_total_s:.3f} s (build {s.time_build_s:.3f}, ground {s.time_ground_s:.3f}, "
                 f"search {s.time_search_s:.3f}{inner})" +
                 (f"; validated by {s.extra.get('validated_by', 'UP')} in {s.time_validate_s:.3f} s"
                  if res.solved else ""))
    return "\n".join(lines)


def timeout_result(err, planner: str, domain: str, time_build_s: float):
    """The :class:`~vkc_up.planners.PlanResult` of a call whose deadline ran out before the planner ran
    (``err``: the :class:`~vkc_up.deadline.DeadlineExceeded`)."""
    from vkc_up.planners.result import PlanResult, PlanStats

    stats = PlanStats(time_build_s=time_build_s, time_total_s=time_build_s)
    return PlanResult("timeout", planner, domain, [], stats, str(err))


def _budget(deadline) -> float | None:
    """The seconds the planner gets: what the deadline has left (raises DeadlineExceeded if nothing)."""
    deadline.check("building the task")
    left = deadline.remaining()
    return None if left is None else max(left, 1e-3)  # the planners take budgets > 0 only


def solve_within(problem, planner: str, deadline, domain: str, time_build_s: float):
    """Solve a unified-planning problem with the time the deadline has left; a timeout result if none is left."""
    from vkc_up.deadline import DeadlineExceeded
    from vkc_up.planners import solve

    try:
        timeout_s = _budget(deadline)
    except DeadlineExceeded as err:
        return timeout_result(err, planner, domain, time_build_s)
    return solve(problem, planner, timeout_s=timeout_s, domain=domain, time_build_s=time_build_s)


def solve_pddl_within(text, planner: str, deadline, domain: str, time_build_s: float):
    """Solve the PDDL ``text`` (a :class:`~vkc_up.domains.lifted_pddl.PddlText`) on the route
    ``vkc-up solve`` takes (:func:`vkc_up.tasks.solve_pddl`), with the time the deadline has left;
    a timeout result if none is left."""
    from vkc_up.deadline import DeadlineExceeded
    from vkc_up.tasks import solve_pddl

    try:
        timeout_s = _budget(deadline)
    except DeadlineExceeded as err:
        return timeout_result(err, planner, domain, time_build_s)
    return solve_pddl(text, domain, planner, timeout_s, time_build_s)


def _read_task(args: argparse.Namespace, deadline):
    """The task, read within the deadline (a task file's YAML parse and checks build fresh objects
    only, so a timer may stop them: :meth:`~vkc_up.deadline.Deadline.interrupting`)."""
    with deadline.interrupting("reading the task"):
        return task_from_args(args)


def _plan_task(args: argparse.Namespace, deadline):
    """``(task, result)``: the task built and solved, through PDDL text unless the planner needs UP."""
    import time

    from vkc_up.tasks import needs_up

    if needs_up(args.planner):
        # the libraries load before the build's clock starts, so that time_build_s is the build alone
        from vkc_up.domains import build_problem  # noqa: F401 - get_task: for task_from_args
        from vkc_up.scene.generators import get_task

        start = time.perf_counter()
        task = _read_task(args, deadline)
        problem = build_problem(task, args.domain)
        return task, solve_within(problem, args.planner, deadline, args.domain, time.perf_counter() - start)
    from vkc_up.scene.generators import get_task  # noqa: F401 - for task_from_args
    from vkc_up.tasks import task_pddl

    start = time.perf_counter()
    task = _read_task(args, deadline)
    text = task_pddl(task, args.domain)
    return task, solve_pddl_within(text, args.planner, deadline, args.domain, time.perf_counter() - start)


def run(args: argparse.Namespace) -> int:
    from vkc_up.deadline import Deadline
    from vkc_up.planners.dispatch import prestart

    deadline = Deadline(args.timeout)  # the whole call, library imports included
    prestart(args.planner)  # the LAPKT worker boots on the other core while the task is built
    task, res = _plan_task(args, deadline)
    if args.json:
        emit_json(res.to_dict() | {"task": task.name})
    else:
        print(format_result(res, task.name))
    return 0 if res.solved else 1


def register(subparsers) -> None:
    from vkc_up.planners import DEFAULT_PLANNER

    p = subparsers.add_parser(
        "plan", help=HELP,
        description=__doc__.split("\n\n")[0].replace("``", ""),
        epilog="planners: fd (= fd:lama-first), fd:lama-first, fd:lazy-gbfs-ff, fd:astar-blind, "
               "fd:astar-lmcut, fd:'SEARCH STRING', iws, siw, bfws. Exit status 0 solved, 1 not solved, "
               "2 bad input.")
    add_task_arguments(p)
    p.add_argument("--planner", default=DEFAULT_PLANNER, help=f"planner (default {DEFAULT_PLANNER})")
    p.add_argument("--timeout", type=timeout_seconds, default=None, metavar="SEC",
                   help="time budget of the whole call in seconds: building, grounding and search (default: none)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)
