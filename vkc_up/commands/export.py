"""``vkc-up export``: write a task's planning problem as ``domain.pddl`` and ``problem.pddl``.

Examples::

    vkc-up export --task rearrange --objects 8 --seed 0 --domain vkc --out out/r8
    vkc-up export --task arena --domain conventional --out out/arena --spec

The files are written by :mod:`vkc_up.domains.lifted_pddl` without importing unified-planning, as
UP's ``PDDLWriter`` writes the same problem; Fast Downward and UP's ``PDDLReader`` read them.
Nothing is written unless everything succeeds (files go through a temporary folder).
"""

from __future__ import annotations

import argparse

from vkc_up.commands._common import emit_json
from vkc_up.commands.plan import add_task_arguments, task_from_args

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "write a task's domain.pddl and problem.pddl"


def run(args: argparse.Namespace) -> int:
    from vkc_up.atomic_io import write_folder_atomic
    from vkc_up.domains.encodings import build_model
    from vkc_up.domains.lifted_pddl import to_pddl
    from vkc_up.domains.pddl_export import DOMAIN_FILE, PROBLEM_FILE

    task = task_from_args(args)
    domain, problem = to_pddl(build_model(task, args.domain))
    files = {DOMAIN_FILE: domain, PROBLEM_FILE: problem}
    if args.spec:
        from vkc_up.scene.spec import task_to_yaml

        files["task.yaml"] = task_to_yaml(task)
    written = write_folder_atomic(args.out, files)
    if args.json:
        emit_json({"task": task.name, "domain": args.domain,
                   "files": {name: str(path) for name, path in written.items()}})
    else:
        for path in written.values():
            print(path)
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("export", help=HELP,
                              description=__doc__.split("\n\n")[0].replace("``", ""))
    add_task_arguments(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--spec", action="store_true", help="also write the task spec as task.yaml")
    p.add_argument("--json", action="store_true", help="print the written paths as JSON")
    p.set_defaults(func=run)
