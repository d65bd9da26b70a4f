"""``vkc-up solve``: solve any PDDL domain and problem a user brings.

Examples::

    vkc-up solve pddl/vkc/rearrange_m8_s0/domain.pddl pddl/vkc/rearrange_m8_s0/problem.pddl
    vkc-up solve domain.pddl problem.pddl --planner fd:lazy-gbfs-ff --timeout 60 --json

The files are read with Fast Downward's semantics: ``fd...`` planners run Fast Downward on the files
themselves, ``iws`` / ``siw`` / ``bfws`` search the task Fast Downward's front end instantiates, and every
plan is replayed on an independent parse of the files (see :mod:`vkc_up.planners.pddl_files`). Bad or
unsupported input is exit status 2 with one line naming the file and line; otherwise as for
``vkc-up plan`` (0 solved; 1 ``unsolvable``, ``not_found``, ``timeout`` or ``error``).
"""

from __future__ import annotations

import argparse

from vkc_up.commands._common import emit_json, timeout_seconds

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "solve PDDL files you bring"


def run(args: argparse.Namespace) -> int:
    from vkc_up.planners.dispatch import prestart

    prestart(args.planner)  # the LAPKT worker boots on the other core while the files are read
    from vkc_up.commands.plan import format_result
    from vkc_up.planners.pddl_files import solve_files

    res = solve_files(args.domain_file, args.problem_file, args.planner, timeout_s=args.timeout)
    task = res.stats.extra.get("problem", "")
    if args.json:
        emit_json(res.to_dict() | {"task": task})
    else:
        print(format_result(res, task, header=f"problem {task} of domain {res.domain}"))
    return 0 if res.solved else 1


def register(subparsers) -> None:
    from vkc_up.planners import DEFAULT_PLANNER

    p = subparsers.add_parser("solve", help=HELP,
                              description=__doc__.split("\n\n")[0].replace("``", ""))
    p.add_argument("domain_file", metavar="DOMAIN.pddl")
    p.add_argument("problem_file", metavar="PROBLEM.pddl")
    p.add_argument("--planner", default=DEFAULT_PLANNER, help=f"planner (default {DEFAULT_PLANNER})")
    p.add_argument("--timeout", type=timeout_seconds, default=None, metavar="SEC",
                   help="time budget of the whole call in seconds: reading, grounding and search (default: none)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)
