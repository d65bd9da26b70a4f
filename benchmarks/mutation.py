"""Mutation testing of the oracles: how many mutants of each checking module the tests kill.

The modules that decide correctness -- the plan checkers, the trajectory verifier, the replay's
collision report, the robot-file and task-model validators -- are mutated one at a time with mutmut
(``pip install -e ".[mutation]"``): each mutant (an operator, constant or call changed in one place)
is run against the few fast tests that cover the module, and a mutant the tests still pass "survived".

Each module runs in its own scratch copy of the repository (``git ls-files``), so the checkout is never
touched, under ``nice -n 19`` and with one mutmut worker (``--max-children``), since the machine is
shared. mutmut runs, per mutant, only the selected tests that executed the mutated function.

Run::

    python benchmarks/mutation.py                          # every module below, one after another
    python benchmarks/mutation.py --modules pddl_check,verify --max-children 2
    python benchmarks/mutation.py --stubs      # each README check stubbed by hand: which tests fail

``--stubs`` writes ``benchmarks/results/mutation_stubs.json``.

Writes ``benchmarks/results/mutation.json`` (``--out``): per module, mutants killed (tests failed, or
timed out) / survived / covered by no selected test / other (suspicious, segfault), the share killed of
all mutants, seconds, and the surviving mutants with their diffs; ``--table`` prints the README's table
of a result file. The table and the reasons for the survivors are in ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "mutation.json"

#: module label -> (file to mutate, the fast tests that cover it: pytest arguments)
MODULES = {
    "pddl_check": ("vkc_up/planners/pddl_check.py",
                   ["tests/planners/test_pddl_check.py", "tests/planners/test_plan_check_guard.py",
                    "tests/planners/test_pddl_files.py", "-k",
                    "not ups_reading and not fd_route and not cannot_take and not read_pddl and not fd_search"]),
    "validate": ("vkc_up/planners/validate.py",
                 ["tests/planners/test_plan_validation.py", "tests/planners/test_fd_validate.py",
                  "tests/planners/test_plan_check_guard.py", "tests/planners/test_up_check_steps.py",
                  "-k", "validat or up_route or numeric"]),
    "up_check": ("vkc_up/planners/up_check.py",
                 ["tests/planners/test_up_check_steps.py", "tests/planners/test_up_check.py",
                  "tests/planners/test_plan_validation.py", "-k", "not lama and not agree"]),
    "verify": ("vkc_up/timing/verify.py", ["tests/timing/test_timing_verify.py",
                                           "tests/timing/test_timing_verify_edges.py"]),
    "replay": ("vkc_up/timing/replay.py", ["tests/timing/test_timing_replay.py",
                                           "tests/timing/test_timing_replay_report.py"]),
    "robot_schema": ("vkc_up/robots/schema.py", ["tests/robots/test_robot_schema.py", "tests/robots/test_robot_errors.py"]),
    "model_checks": ("vkc_up/scene/model_checks.py", ["tests/scene/test_scene_model_checks.py",
                                                      "tests/scene/test_scene_urdf_bad_input.py"]),
    "urdf_io": ("vkc_up/kinematics/urdf_io.py", ["tests/kinematics/test_kin_urdf_checks.py",
                                                 "tests/kinematics/test_kin_tree.py",
                                                 "tests/kinematics/test_kin_mimic.py"]),
    "srdf": ("vkc_up/robots/srdf.py", ["tests/robots/test_robot_srdf.py", "tests/robots/test_robot_srdf_messages.py"]),
}
#: the README's checks, each stubbed out by hand: label -> (file, text, replacement, pytest arguments)
STUBS = {
    "file-route plan check": ("vkc_up/planners/pddl_files.py", "res.stats.time_validate_s = check(plan)",
                              "res.stats.time_validate_s = 0.001", ["tests/planners", "tests/commands/test_cmd_plan.py",
                                                                    "tests/commands/test_cmd_solve.py"]),
    "LAPKT file-route plan check": ("vkc_up/planners/width_search.py",
                                    "stats.time_validate_s = self.source.check(plan)",
                                    "stats.time_validate_s = 0.001", ["tests/planners"]),
    "UP-route plan check": ("vkc_up/planners/validate.py", "    start = time.perf_counter()\n    try:\n",
                            "    return 0.001\n    start = time.perf_counter()\n    try:\n", ["tests/planners"]),
    "UP-route simulator": ("vkc_up/planners/up_check.py", "        state = self.init\n",
                           "        return\n        state = self.init\n", ["tests/planners"]),
    "trajectory verification": ("vkc_up/timing/verify.py", "    report.ok = False\n    report.violations.append(msg)",
                                "    return", ["tests/timing"]),
    "replay collision check": ("vkc_up/timing/replay.py", "contacts = world.contacts(opts.margin)", "contacts = []",
                               ["tests/timing"]),
    "replay collision flag": ("vkc_up/timing/replay.py", "            report.ok = False\n", "", ["tests/timing"]),
    "bad input exit 2": ("vkc_up/cli.py", "print(_error_line(prog, str(err)), file=sys.stderr)\n        return 2",
                         "print(_error_line(prog, str(err)), file=sys.stderr)\n        return 1",
                         ["tests/commands/test_cmd_plan.py", "tests/commands/test_cmd_solve.py",
                          "tests/scene/test_scene_urdf_bad_input.py"]),
}
#: mutmut's exit codes: tests failed (1, 3: pytest internal error), a type check (37) or a time-out (a
#: hang the tests' timeout caught: 36, 24, -24, 152, 255) kill a mutant; 33 / 5 is "no test covers it"
STATUS = {1: "killed", 3: "killed", 37: "killed", 36: "killed", 24: "killed", -24: "killed", 152: "killed",
          255: "killed", 0: "survived", 33: "no test", 5: "no test"}


def _scratch_copy() -> Path:
    """The repository's tracked and new files (not ignored ones) in a fresh temporary folder."""
    root = Path(tempfile.mkdtemp(prefix="vkc_mutation_"))
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, root / rel)
    return root


def _config(path: str, tests: list[str]) -> str:
    lines = ["[mutmut]", "source_paths = vkc_up/", f"only_mutate = {path}", "also_copy = pddl/", "    urdf/",
             "pytest_add_cli_args_test_selection = " + "\n    ".join(tests),
             "pytest_add_cli_args = -p no:cacheprovider", ""]
    return "\n".join(lines)


def run_module(label: str, max_children: int) -> dict:
    """Mutate one module in a scratch copy and count what the tests kill."""
    path, tests = MODULES[label]
    work = _scratch_copy()
    try:
        with open(work / "setup.cfg", "a", encoding="utf-8") as f:
            f.write("\n" + _config(path, tests))
        start = time.perf_counter()
        run = subprocess.run(["nice", "-n", "19", sys.executable, "-m", "mutmut", "run", "--max-children",
                              str(max_children)], cwd=work, capture_output=True, text=True)
        seconds = time.perf_counter() - start
        meta = work / "mutants" / f"{path}.meta"
        if not meta.is_file():
            return {"module": label, "file": path, "error": (run.stdout + run.stderr)[-2000:]}
        codes = json.loads(meta.read_text())["exit_code_by_key"]
        status = {name: STATUS.get(code, "other") for name, code in codes.items()}
        survived = sorted(n for n, s in status.items() if s == "survived")
        diffs = {n: subprocess.run([sys.executable, "-m", "mutmut", "show", n], cwd=work, capture_output=True,
                                   text=True).stdout[-1500:] for n in survived}
        killed = sum(s == "killed" for s in status.values())
        untested = sorted(n for n, s in status.items() if s == "no test")
        other = sorted(n for n, s in status.items() if s == "other")
        return {"module": label, "file": path, "tests": tests, "mutants": len(status), "killed": killed,
                "by_function": by_function(status),
                "survived": len(survived), "no_test": len(untested), "other": len(other),
                "killed_ratio": round(killed / max(len(status), 1), 3), "seconds": round(seconds, 1),
                "untested": untested,
                "surviving": [{"name": n, "diff": diffs[n]} for n in survived],
                "other_mutants": {n: codes[n] for n in other}}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def function_of(mutant: str) -> str:
    """``pkg.mod.x_name__mutmut_3`` -> ``name``; ``pkg.mod.xǁClassǁmethod__mutmut_3`` -> ``Class.method``."""
    name = mutant.rsplit("__mutmut_", 1)[0].rsplit(".", 1)[-1]
    return name[2:].replace("ǁ", ".") if name.startswith(("x_", "xǁ")) else name


def by_function(status: dict[str, str]) -> dict[str, dict[str, int]]:
    """Mutants and killed mutants per mutated function (a module's reader and writer apart)."""
    out: dict[str, dict[str, int]] = {}
    for name, s in status.items():
        row = out.setdefault(function_of(name), {"mutants": 0, "killed": 0})
        row["mutants"] += 1
        row["killed"] += s == "killed"
    return dict(sorted(out.items()))


def run_stub(label: str) -> dict:
    """Stub one check in a scratch copy and list the fast tests that fail."""
    path, old, new, tests = STUBS[label]
    work = _scratch_copy()
    try:
        text = (work / path).read_text(encoding="utf-8")
        if text.count(old) != 1:
            return {"stub": label, "error": f"{path}: the text to stub occurs {text.count(old)} times"}
        (work / path).write_text(text.replace(old, new), encoding="utf-8")
        env = {**os.environ, "PYTHONPATH": str(work)}  # the copy's vkc_up before the installed one
        where = subprocess.run([sys.executable, "-c", "import vkc_up; print(vkc_up.__file__)"], cwd=work, env=env,
                               capture_output=True, text=True).stdout.strip()
        if not where.startswith(str(work)):
            return {"stub": label, "error": f"the tests would import {where}, not the stubbed copy"}
        run = subprocess.run(["nice", "-n", "19", sys.executable, "-m", "pytest", "-q", "-rf", "-p", "no:cacheprovider",
                              "-m", "not slow", *tests], cwd=work, env=env, capture_output=True, text=True)
        failed = [ln.split()[1] for ln in run.stdout.splitlines() if ln.startswith("FAILED ")]
        return {"stub": label, "file": path, "tests": tests, "failed": failed,
                "summary": (run.stdout.strip().splitlines() or [""])[-1]}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def markdown_table(modules: list[dict]) -> str:
    """The benchmarks README's table of one result file's modules."""
    lines = ["| module | mutants | killed | survived | no covering test | other | killed |",
             "|---|---|---|---|---|---|---|"]
    for r in modules:
        if "mutants" not in r:
            lines.append(f"| `{r['file']}` | – | – | – | – | run failed |")
            continue
        lines.append(f"| `{r['file']}` | {r['mutants']} | {r['killed']} | {r['survived']} | {r.get('no_test', 0)} | "
                     f"{r['other']} | {r['killed_ratio']:.1%} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--modules", default=",".join(MODULES), help=f"comma-separated, of {', '.join(MODULES)}")
    parser.add_argument("--max-children", type=int, default=1, help="mutmut workers (default 1)")
    parser.add_argument("--out", default=str(RESULTS), help=f"result JSON (default {RESULTS.relative_to(ROOT)})")
    parser.add_argument("--table", action="store_true", help="print the table of --out's results and stop")
    parser.add_argument("--stubs", action="store_true",
                        help=f"stub each README check instead ({', '.join(STUBS)}); list the tests that fail")
    args = parser.parse_args(argv)
    if args.table:
        print(markdown_table(json.loads(Path(args.out).read_text())["modules"]))
        return {}
    if args.stubs:
        return _stubs()
    labels = [m.strip() for m in args.modules.split(",") if m.strip()]
    unknown = [m for m in labels if m not in MODULES]
    if unknown:
        parser.error(f"unknown module(s) {', '.join(unknown)}; expected some of {', '.join(MODULES)}")
    out = Path(args.out)
    kept = json.loads(out.read_text()).get("modules", []) if out.is_file() else []
    rows = []
    for label in labels:  # one module at a time; each result is saved as soon as it is known
        rows.append(run_module(label, args.max_children))
        row = rows[-1]
        print(f"{label:<13} {row.get('mutants', 0):>5} mutants  {row.get('killed', 0):>5} killed  "
              f"{row.get('survived', 0):>4} survived  {row.get('no_test', 0):>3} no test  {row.get('other', 0):>3} other  "
              f"{row.get('killed_ratio', 0):>6.1%}  {row.get('seconds', 0):>7.1f} s", flush=True)
        merged = [r for r in kept if r["module"] not in {r2["module"] for r2 in rows}] + rows
        merged.sort(key=lambda r: list(MODULES).index(r["module"]) if r["module"] in MODULES else 99)
        machine = {"cpus": os.cpu_count(), "load_avg": os.getloadavg(), "python": platform.python_version()}
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps({"machine": machine, "modules": merged}, indent=2) + "\n")
    return {"modules": rows}


def _stubs() -> dict:
    rows = []
    for label in STUBS:
        rows.append(run_stub(label))
        row = rows[-1]
        print(f"{label}: {row.get('error') or str(len(row['failed'])) + ' failed (' + row['summary'] + ')'}", flush=True)
        for test in row.get("failed", []):
            print(f"    {test}", flush=True)
    out = RESULTS.with_name("mutation_stubs.json")
    out.write_text(json.dumps({"load_avg": os.getloadavg(), "stubs": rows}, indent=2) + "\n")
    return {"stubs": rows}


if __name__ == "__main__":
    main()
