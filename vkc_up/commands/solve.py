"""``vkc-up solve``: solve any PDDL domain and problem a user brings.

Examples::

    vkc-up solve pddl/vkc/rearrange_m8_s0/domain.pddl pddl/vkc/rearrange_m8_s0/problem.pddl
    vkc-up solve domain.pddl problem.pddl --planner fd:lazy-gbfs-ff --timeout 60 --json

The files are read with unified-planning's ``PDDLReader`` (``time_build_s`` is the parse time), solved by
the chosen planner and the plan is checked with UP's validator. Exit status as for ``vkc-up plan``.
"""

from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

from vkc_up.commands._common import emit_json, positive_float
from vkc_up.deadline import DeadlineExceeded
from vkc_up.errors import PlanningError, brief


#: the largest PDDL file ``vkc-up solve`` reads (UP's reader needs minutes for a few megabytes).
MAX_PDDL_BYTES = 16 << 20


def _first_line(err: Exception) -> str:
    if isinstance(err, KeyError) and err.args:  # UP's reader looks names up in dicts
        return f"{brief(err.args[0], 60)} is not declared (an unknown type, object or predicate)"
    text = str(err).strip() or type(err).__name__
    return " ".join(text.split())[:300]


def _declared_name(path: str, keyword: str) -> str | None:
    """The name after ``(domain`` / ``(:domain`` in a PDDL file, or None."""
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    m = re.search(rf"\(\s*{keyword}\s+([^\s()]+)", text, re.IGNORECASE)
    return m.group(1) if m else None


def _check_same_domain(domain_path: str, problem_path: str) -> None:
    """A problem names the domain it is for; solving it with another would give a meaningless plan."""
    domain, wanted = _declared_name(domain_path, "domain"), _declared_name(problem_path, ":domain")
    if domain is not None and wanted is not None and domain.lower() != wanted.lower():
        raise PlanningError(f"{problem_path}: the problem is for domain {brief(wanted, 60)}, but "
                            f"{domain_path} defines domain {brief(domain, 60)}")


def read_pddl(domain_path: str, problem_path: str):
    """Parse a PDDL domain and problem with UP's ``PDDLReader``.

    Raises:
        PlanningError: a file is missing or does not parse; the message names the file.
    """
    from unified_planning.io import PDDLReader

    for label, path in (("domain", domain_path), ("problem", problem_path)):
        p = Path(path)
        if not p.is_file():
            raise PlanningError(f"{path}: no such {label} file")
        if p.stat().st_size > MAX_PDDL_BYTES:
            raise PlanningError(f"{path}: {label} file larger than {MAX_PDDL_BYTES >> 20} MB")
    try:
        problem = PDDLReader().parse_problem(domain_path, problem_path)
    except DeadlineExceeded:
        raise
    except Exception as err:  # pyparsing / UP errors of many kinds; the user gets one line
        problem_err = err
    else:
        _check_same_domain(domain_path, problem_path)
        return problem
    try:  # which file is at fault? parse the domain alone
        PDDLReader().parse_problem(domain_path, None)
    except DeadlineExceeded:
        raise
    except Exception as err:
        raise PlanningError(f"{domain_path}: cannot parse PDDL domain: {_first_line(err)}") from None
    _check_same_domain(domain_path, problem_path)
    raise PlanningError(f"{problem_path}: cannot parse PDDL problem for domain {domain_path}: "
                        f"{_first_line(problem_err)}") from None


def _domain_name(path: str) -> str:
    try:
        return _declared_name(path, "domain") or Path(path).stem
    except OSError:
        return Path(path).stem


def run(args: argparse.Namespace) -> int:
    from vkc_up.commands.plan import format_result, solve_within, timeout_result
    from vkc_up.deadline import Deadline

    deadline = Deadline(args.timeout)
    try:  # deadline: UP's reader has no check points of its own; a timer stops it
        with deadline.interrupting("reading the PDDL files"):
            problem = read_pddl(args.domain_file, args.problem_file)
    except DeadlineExceeded as err:
        build, name = time.perf_counter() - deadline.start, None
        res = timeout_result(err, args.planner, _domain_name(args.domain_file), build)
    else:
        name, build = problem.name, time.perf_counter() - deadline.start
        res = solve_within(problem, args.planner, deadline, _domain_name(args.domain_file), build)
    name = name or Path(args.problem_file).stem
    if args.json:
        emit_json(res.to_dict() | {"task": name})
    else:
        print(format_result(res, name, header=f"problem {name} of domain {res.domain}"))
    return 0 if res.solved else 1


def register(subparsers) -> None:
    from vkc_up.planners import DEFAULT_PLANNER

    p = subparsers.add_parser("solve", help="solve PDDL files you bring",
                              description=__doc__.split("\n\n")[0].replace("``", ""))
    p.add_argument("domain_file", metavar="DOMAIN.pddl")
    p.add_argument("problem_file", metavar="PROBLEM.pddl")
    p.add_argument("--planner", default=DEFAULT_PLANNER, help=f"planner (default {DEFAULT_PLANNER})")
    p.add_argument("--timeout", type=positive_float, default=None, metavar="SEC",
                   help="time budget of the whole call in seconds: reading, grounding and search (default: none)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)
