"""unified-planning's example suite through the LAPKT engines and Fast Downward.

For every example of the installed unified-planning (``get_example_problems()``) and every engine
(``bfws``, ``siw``, ``iws``, ``fast-downward``): whether ``supports(problem.kind)`` accepts it, the
status of a one-shot solve, whether UP's validator accepts the plan, and the wall time of the solve.
Writes ``results/up_conformance.json`` and ``results/up_conformance.md`` and prints the Markdown table.

Usage: ``python benchmarks/up_conformance.py [--timeout 30] [--out benchmarks/results]``
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

ENGINES = ("bfws", "siw", "iws", "fast-downward")
OUT = Path(__file__).parent / "results"


def run_one(engine: str, problem, timeout_s: float) -> dict:
    """One engine on one problem: ``supported``, ``status``, ``valid``, ``time_s`` (None when not run)."""
    import unified_planning.shortcuts as ups
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.engines import ValidationResultStatus

    row = {"supported": ups.get_environment().factory.engine(engine).supports(problem.kind),
           "status": None, "valid": None, "time_s": None}
    if not row["supported"]:
        return row
    start = time.perf_counter()
    try:
        with ups.OneshotPlanner(name=engine) as planner:
            result = planner.solve(problem, timeout=timeout_s)
    except Exception as exc:  # noqa: BLE001 - an exception through solve() is what this table records
        row.update(status=f"exception: {type(exc).__name__}", time_s=time.perf_counter() - start)
        return row
    row["time_s"] = time.perf_counter() - start
    row["status"] = result.status.name
    if result.status in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY):
        with ups.PlanValidator(problem_kind=problem.kind, plan_kind=result.plan.kind) as validator:
            row["valid"] = validator.validate(problem, result.plan).status == ValidationResultStatus.VALID
        row["plan_length"] = len(result.plan.actions)
    return row


def run(timeout_s: float) -> dict:
    import unified_planning
    import unified_planning.shortcuts as ups
    from unified_planning.test.examples import get_example_problems

    import vkc_up  # noqa: F401  (registers the LAPKT engines)

    ups.get_environment().credits_stream = None
    rows = []
    for name, example in get_example_problems().items():
        cells = {engine: run_one(engine, example.problem, timeout_s) for engine in ENGINES}
        if any(c["supported"] for c in cells.values()):
            rows.append({"example": name, "solvable": example.solvable, "engines": cells})
    return {"unified_planning": unified_planning.__version__, "timeout_s": timeout_s,
            "machine": f"{platform.machine()}, Python {platform.python_version()}",
            "examples": len(get_example_problems()), "rows": rows}


def _cell(c: dict) -> str:
    if not c["supported"]:
        return "–"
    status = {"SOLVED_SATISFICING": "solved", "SOLVED_OPTIMALLY": "solved (optimal)",
              "UNSOLVABLE_PROVEN": "unsolvable", "UNSOLVABLE_INCOMPLETELY": "none found",
              "TIMEOUT": "timeout", "INTERNAL_ERROR": "error"}.get(c["status"], c["status"])
    valid = "" if c["valid"] is None else (", valid" if c["valid"] else ", INVALID")
    return f"{status}{valid}, {c['time_s']:.2f} s"


def markdown(result: dict) -> str:
    """The table: one row per example some engine supports; '–' where an engine does not support it."""
    lines = [f"unified-planning {result['unified_planning']}: {len(result['rows'])} of {result['examples']} "
             f"examples supported by at least one engine; per-solve limit {result['timeout_s']:g} s; time = "
             "wall time of OneshotPlanner.solve (LAPKT engines: one persistent worker process; Fast Downward: "
             "a subprocess per solve).", "",
             "| example | " + " | ".join(ENGINES) + " |", "|---|" + "---|" * len(ENGINES)]
    for row in result["rows"]:
        lines.append(f"| {row['example']} | " + " | ".join(_cell(row["engines"][e]) for e in ENGINES) + " |")
    totals = []
    for e in ENGINES:
        cells = [r["engines"][e] for r in result["rows"]]
        sup = sum(c["supported"] for c in cells)
        solved = sum(bool(c["status"] and c["status"].startswith("SOLVED")) for c in cells)
        valid = sum(bool(c["valid"]) for c in cells)
        totals.append(f"{sup} / {solved} / {valid}")
    lines.append("| **supported / solved / valid** | " + " | ".join(totals) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=30.0, help="per-solve limit in seconds (default 30)")
    parser.add_argument("--out", type=Path, default=OUT, help="folder for up_conformance.json / .md")
    args = parser.parse_args(argv)
    result = run(args.timeout)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "up_conformance.json").write_text(json.dumps(result, indent=1) + "\n")
    table = markdown(result)
    (args.out / "up_conformance.md").write_text(table)
    print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
