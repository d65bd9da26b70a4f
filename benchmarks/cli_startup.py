"""Fresh-process wall times of the ``vkc-up`` command line, beside Fast Downward on the same files.

Every case is run once untimed (as a user's first run, it writes Python's bytecode caches), then
``--runs`` times, each in a new process (nothing is cached between runs but the bytecode and the
operating system's file cache), and reported as min / median / max wall seconds. The cases:

- ``help``: ``vkc-up --help``;
- ``import``: ``python -c "import vkc_up"``;
- ``up-environment``: constructing unified-planning's global environment in a bare interpreter (its
  factory imports ``unified_planning.engines``, hence ConfigSpace and ``scipy.stats``, and every
  installed planner integration): the floor of any command that builds or reads a UP ``Problem``;
- ``plan``: ``vkc-up plan --task rearrange --objects 16 --json`` (default planner), with the
  ``time_total_s`` it reports;
- ``export``: ``vkc-up export --task rearrange --objects 16 --domain conventional --out DIR``;
- ``solve``: ``vkc-up solve`` on the exported pair (default planner), with its ``time_total_s``;
- ``solve-fd``: the same with ``--planner fd:lazy-gbfs-ff``;
- ``fd``: the Fast Downward driver that up-fast-downward ships, run directly on the exported pair with
  lazy GBFS-FF (``--search "lazy_greedy([ff()], preferred=[ff()])"``), the anchor;
- ``fd-vkc``: the same driver on the VKC encoding's exported pair, the task ``plan`` solves: the
  anchor of ``plan`` (the ratio of their medians is printed under the table).

The machine's load average before and after is recorded beside the figures: on a busy machine they
are slower. Writes ``results/cli_startup.json`` and ``results/cli_startup.md`` (``--name`` changes the
stem) and prints the Markdown table.

Usage: ``python benchmarks/cli_startup.py [--runs 7] [--objects 16] [--out benchmarks/results]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

OUT = Path(__file__).parent / "results"
FD_SEARCH = "lazy_greedy([ff()], preferred=[ff()])"

#: case -> the target of issue 15 on its wall time in seconds (None: no target)
WALL_TARGETS = {"help": 0.3, "import": 1.0, "plan": 1.0, "solve": 1.0}
#: case -> the target on the ``time_total_s`` the command reports
TOTAL_TARGETS = {"solve": 0.3}


def vkc_up_command() -> list[str]:
    """The ``vkc-up`` console script of this interpreter's environment (as a user runs it)."""
    script = Path(sys.executable).with_name("vkc-up")
    if script.is_file():
        return [str(script)]
    found = shutil.which("vkc-up")
    if found is None:
        raise SystemExit("vkc-up is not installed in this environment")
    return [found]


def fd_driver() -> list[str]:
    """The Fast Downward driver shipped by up-fast-downward, found without importing the package."""
    import importlib.util

    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        raise SystemExit("up-fast-downward is not installed")
    return [sys.executable, str(Path(spec.origin).parent / "downward" / "fast-downward.py")]


def user_environment() -> dict[str, str]:
    """This process's environment as a user's shell has it: with bytecode caching on.

    A development shell may set ``PYTHONDONTWRITEBYTECODE``; every fresh process would then recompile
    the modules it imports, which no installed ``vkc-up`` does after its first run.
    """
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def timed(cmd: list[str], cwd: Path) -> tuple[float, str]:
    """Wall seconds of one fresh process running ``cmd`` and its stdout; a failure stops the benchmark."""
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False, env=user_environment())
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr[-2000:]}")
    return wall, proc.stdout


def cases(objects: int, pair: Path, scratch: Path, vkc_pair: Path) -> dict[str, list[str]]:
    """case name -> command line."""
    cli = vkc_up_command()
    files = [str(pair / "domain.pddl"), str(pair / "problem.pddl")]
    vkc_files = [str(vkc_pair / "domain.pddl"), str(vkc_pair / "problem.pddl")]
    return {
        "help": [*cli, "--help"],
        "import": [sys.executable, "-c", "import vkc_up"],
        "up-environment": [sys.executable, "-c",
                           "from unified_planning.environment import get_environment; get_environment()"],
        "plan": [*cli, "plan", "--task", "rearrange", "--objects", str(objects), "--json"],
        "export": [*cli, "export", "--task", "rearrange", "--objects", str(objects), "--domain",
                   "conventional", "--out", str(scratch / "export")],
        "solve": [*cli, "solve", *files, "--json"],
        "solve-fd": [*cli, "solve", *files, "--planner", "fd:lazy-gbfs-ff", "--json"],
        "fd": [*fd_driver(), "--plan-file", str(scratch / "fd_plan"), "--sas-file", str(scratch / "fd.sas"),
               *files, "--search", FD_SEARCH],
        "fd-vkc": [*fd_driver(), "--plan-file", str(scratch / "fd_vkc_plan"), "--sas-file",
                   str(scratch / "fd_vkc.sas"), *vkc_files, "--search", FD_SEARCH],
    }


def summary(values: list[float]) -> dict[str, float]:
    return {"min": min(values), "median": statistics.median(values), "max": max(values)}


def measure(objects: int, runs: int) -> dict:
    """Every case ``runs`` times, interleaved (case after case, ``runs`` rounds) so that a passing burst of
    load spreads over all cases instead of spoiling one."""
    with tempfile.TemporaryDirectory(prefix="vkc_cli_startup_") as tmp:
        scratch = Path(tmp)
        pair = scratch / "pair"
        cli = vkc_up_command()
        timed([*cli, "export", "--task", "rearrange", "--objects", str(objects), "--domain", "conventional",
               "--out", str(pair)], scratch)
        vkc_pair = scratch / "vkc_pair"
        timed([*cli, "export", "--task", "rearrange", "--objects", str(objects), "--domain", "vkc",
               "--out", str(vkc_pair)], scratch)
        commands = cases(objects, pair, scratch, vkc_pair)
        walls: dict[str, list[float]] = {name: [] for name in commands}
        totals: dict[str, list[float]] = {}
        plan_lengths: dict[str, set[int]] = {}
        for cmd in commands.values():  # untimed: writes the bytecode caches a first run writes
            timed(cmd, scratch)
        load_before = os.getloadavg()
        for _ in range(runs):
            for name, cmd in commands.items():
                wall, out = timed(cmd, scratch)
                walls[name].append(wall)
                if cmd[-1] == "--json":
                    doc = json.loads(out)
                    totals.setdefault(name, []).append(doc["stats"]["time_total_s"])
                    plan_lengths.setdefault(name, set()).add(len(doc["plan"]))
        load_after = os.getloadavg()
    return {
        "objects": objects, "runs": runs, "python": platform.python_version(), "cpus": os.cpu_count(),
        "load_before": load_before, "load_after": load_after,
        "commands": {name: " ".join(cmd) for name, cmd in commands.items()},
        "wall_s": {name: summary(v) for name, v in walls.items()},
        "time_total_s": {name: summary(v) for name, v in totals.items()},
        "plan_lengths": {name: sorted(v) for name, v in plan_lengths.items()},
    }


def markdown(result: dict) -> str:
    """The result as a Markdown table (seconds)."""
    lines = [f"Fresh-process wall seconds, {result['runs']} runs each, rearrangement with {result['objects']} "
             f"objects; {result['cpus']} CPUs, load average {result['load_before'][0]:.2f} before, "
             f"{result['load_after'][0]:.2f} after.", "",
             "| case | wall min | wall median | wall max | target | time_total_s median | target |",
             "|---|---|---|---|---|---|---|"]
    for name, w in result["wall_s"].items():
        tot = result["time_total_s"].get(name)
        wall_target = WALL_TARGETS.get(name)
        total_target = TOTAL_TARGETS.get(name)
        lines.append(
            f"| {name} | {w['min']:.3f} | {w['median']:.3f} | {w['max']:.3f} | "
            f"{'' if wall_target is None else f'≤ {wall_target:g}'} | "
            f"{'' if tot is None else format(tot['median'], '.3f')} | "
            f"{'' if total_target is None else f'≤ {total_target:g}'} |")
    walls = result["wall_s"]
    if "plan" in walls and "fd-vkc" in walls:
        lines += ["", f"`plan` / `fd-vkc` (wall medians): {walls['plan']['median'] / walls['fd-vkc']['median']:.2f}× "
                      "(target ≤ 1.5×)."]
    lines += ["", "Commands:", ""] + [f"- `{name}`: `{cmd}`" for name, cmd in result["commands"].items()]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="fresh-process runs per case (default 7)")
    parser.add_argument("--objects", type=int, default=16, help="objects of the rearrangement (default 16)")
    parser.add_argument("--out", type=Path, default=OUT, help="results folder (default benchmarks/results)")
    parser.add_argument("--name", default="cli_startup", help="stem of the result files (default cli_startup)")
    args = parser.parse_args(argv)
    result = measure(args.objects, args.runs)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{args.name}.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    text = markdown(result)
    (args.out / f"{args.name}.md").write_text(text, encoding="utf-8")
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
