"""``vkc-up bench``: the project's benchmarks, one sub-command each.

Examples::

    vkc-up bench planners                       # the full planner comparison (paper Fig. 4d)
    vkc-up bench planners --objects 2,4 --trials 3 --extend 0 --no-readme
    vkc-up bench planners --executor dask --scheduler tcp://127.0.0.1:8786

The benchmark scripts live in the repository's ``benchmarks/`` folder (they write
``benchmarks/results/`` and ``benchmarks/README.md``); this command loads them from there, so it needs a
source checkout (an editable install). To add a benchmark, add an entry to :data:`BENCHES`: a name, a
help line, the script file, and the names of its ``add_arguments(parser)`` / ``run_from_args(args)`` /
``print_headline(result)`` functions.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.machinery
import importlib.util
import sys
from pathlib import Path

from vkc_up.errors import VkcError

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "run a benchmark (planners, ...)"

BENCH_DIR = Path(__file__).resolve().parents[2] / "benchmarks"

#: name -> (help, script file in benchmarks/)
BENCHES: dict[str, tuple[str, str]] = {
    "planners": ("planner comparison on the rearrangement task, VKC vs conventional (paper Fig. 4d)",
                 "planner_comparison.py"),
    "motion": ("drawer / door opening, VKC vs non-VKC motion instantiation (paper Fig. 5b)",
               "motion_drawer.py"),
}


def load_bench(script: str):
    """Import a benchmark script from ``benchmarks/`` as ``benchmarks.<name>``.

    ``benchmarks`` is made a package whose one search location is the checkout's ``benchmarks/``
    folder (nothing goes on ``sys.path``, so no other module of the repository root can shadow an
    installed one), and the script is imported under it: a stable name, by which forked process
    pools unpickle its functions, and by which its siblings import each other (a remote Dask
    worker needs the same checkout importable by that name).
    """
    path = BENCH_DIR / script
    if not path.is_file():
        raise VkcError(f"benchmark script {path} not found: `vkc-up bench` needs a source checkout of vkc_up")
    pkg = sys.modules.get("benchmarks")
    if pkg is None or str(BENCH_DIR) not in list(getattr(pkg, "__path__", [])):
        spec = importlib.machinery.ModuleSpec("benchmarks", None, is_package=True)
        spec.submodule_search_locations = [str(BENCH_DIR)]
        sys.modules["benchmarks"] = importlib.util.module_from_spec(spec)
    return importlib.import_module(f"benchmarks.{path.stem}")


class _LazyBench:
    """Defers importing a benchmark script until its sub-command runs (keeps `vkc-up --help` fast)."""

    def __init__(self, script: str) -> None:
        self.script = script

    def __call__(self, args: argparse.Namespace) -> int:
        module = load_bench(self.script)
        result = module.run_from_args(args)
        module.print_headline(result)
        return 0


def register(subparsers) -> None:
    parser = subparsers.add_parser("bench", help=HELP,
                                   description="Run one of the project's benchmarks.")
    sub = parser.add_subparsers(dest="bench", metavar="BENCH")
    sub.required = True
    for name, (help_text, script) in BENCHES.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if (BENCH_DIR / script).is_file():
            load_bench(script).add_arguments(p)
        p.set_defaults(func=_LazyBench(script))
