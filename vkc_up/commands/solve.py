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
from vkc_up.errors import PlanningError

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "solve PDDL files you bring"


def _first_line(err: Exception) -> str:
    text = str(err).strip() or type(err).__name__
    return " ".join(text.split())[:300]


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
    try:
        return PDDLReader().parse_problem(domain_path, problem_path)
    except Exception as err:  # pyparsing / UP errors of many kinds; the user gets one line
        problem_err = err
    try:  # which file is at fault? parse the domain alone
        PDDLReader().parse_problem(domain_path, None)
    except Exception as err:
        raise PlanningError(f"{domain_path}: cannot parse PDDL domain: {_first_line(err)}") from None
    raise PlanningError(f"{problem_path}: cannot parse PDDL problem for domain {domain_path}: "
                        f"{_first_line(problem_err)}") from None


def _domain_name(path: str) -> str:
    m = re.search(r"\(\s*domain\s+([^\s()]+)", Path(path).read_text(encoding="utf-8", errors="replace"),
                  re.IGNORECASE)
    return m.group(1) if m else Path(path).stem


def run(args: argparse.Namespace) -> int:
    from vkc_up.commands.plan import format_result
    from vkc_up.planners import solve

    start = time.perf_counter()
    problem = read_pddl(args.domain_file, args.problem_file)
    build = time.perf_counter() - start
    res = solve(problem, args.planner, timeout_s=args.timeout, domain=_domain_name(args.domain_file),
                time_build_s=build)
    if args.json:
        emit_json(res.to_dict() | {"task": problem.name})
    else:
        print(format_result(res, problem.name, header=f"problem {problem.name} of domain {res.domain}"))
    return 0 if res.solved else 1


def register(subparsers) -> None:
    from vkc_up.planners import DEFAULT_PLANNER

    p = subparsers.add_parser("solve", help=HELP,
                              description=__doc__.split("\n\n")[0].replace("``", ""))
    p.add_argument("domain_file", metavar="DOMAIN.pddl")
    p.add_argument("problem_file", metavar="PROBLEM.pddl")
    p.add_argument("--planner", default=DEFAULT_PLANNER, help=f"planner (default {DEFAULT_PLANNER})")
    p.add_argument("--timeout", type=positive_float, default=None, metavar="SEC",
                   help="planner time budget in seconds (default: none)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)
