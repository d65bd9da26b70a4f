"""Published PDDL domains through the file route: Fast Downward and BFWS, every plan independently checked.

The corpus is the PDDL folders that the installed unified-planning ships in its test package
(``unified_planning/test/pddl/*``: IPC domains such as depot, miconic, citycar, and numeric, temporal
and PDDL+ ones), followed by vkc_up's own exported samples (``pddl/``, ADL with conditional effects). Every problem is solved by ``fd`` (Fast Downward on the files, ``lama-first``) and
``bfws`` (the default BFWS search on Fast Downward's instantiated task) through :func:`vkc_up.planners.solve_files`,
which replays each plan on its own parse of the files; input vkc_up refuses (numeric fluents, durative
actions, ...) is a row with the reason. ``agree`` says whether ``bfws`` reaches the same verdict as
Fast Downward (both solved with checked plans, or the same status); ``UP reading`` whether
unified-planning's ``PDDLReader`` reads the files as Fast Downward does
(:func:`vkc_up.planners.read_pddl`'s cross-check).

Writes ``results/pddl_corpus.json`` and ``results/pddl_corpus.md`` and prints the Markdown table.

Usage: ``python benchmarks/pddl_corpus.py [--timeout 60] [--out benchmarks/results]``
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

PLANNERS = ("fd", "bfws")
OUT = Path(__file__).parent / "results"


REPO_PDDL = Path(__file__).resolve().parent.parent / "pddl"


def corpus() -> list[tuple[str, Path, Path]]:
    """``(name, domain file, problem file)`` of every problem in unified-planning's PDDL test folders,
    then of vkc_up's own exported samples (``pddl/ENCODING/TASK``, named ``vkc_up:ENCODING/TASK``)."""
    import unified_planning.test.pddl as pddl_tests

    out = _folders(sorted(p for p in Path(pddl_tests.__file__).parent.iterdir() if p.is_dir()), "")
    if REPO_PDDL.is_dir():
        out += _folders(sorted(p for p in REPO_PDDL.glob("*/*") if p.is_dir()), "vkc_up:")
    return out


def _folders(folders: list[Path], prefix: str) -> list[tuple[str, Path, Path]]:
    out = []
    for folder in folders:
        files = sorted(folder.glob("*.pddl"))
        domains = [f for f in files if f.stem in ("domain", "d")]
        if len(domains) != 1:
            continue
        for prob in (f for f in files if f not in domains):
            label = f"{folder.parent.name}/{folder.name}" if prefix else f"{folder.name}/{prob.stem}"
            out.append((prefix + label, domains[0], prob))
    return out


def run_one(planner: str, domain: Path, problem: Path, timeout_s: float) -> dict:
    """One planner on one file pair: status, checked plan length, wall time, message."""
    from vkc_up.errors import PlanningError
    from vkc_up.planners import solve_files

    start = time.perf_counter()
    try:
        res = solve_files(str(domain), str(problem), planner, timeout_s=timeout_s)
    except PlanningError as exc:
        return {"status": "refused", "message": str(exc).replace(str(domain.parent) + "/", ""),
                "time_s": time.perf_counter() - start, "plan_length": None}
    return {"status": res.status, "plan_length": res.stats.plan_length if res.solved else None,
            "time_s": time.perf_counter() - start, "time_total_s": res.stats.time_total_s,
            "time_validate_s": res.stats.time_validate_s, "message": res.message}


def up_reading(domain: Path, problem: Path) -> str:
    """``agrees``, ``differs: ...`` or ``cannot read: ...`` for UP's reading of the files."""
    from vkc_up.errors import PlanningError
    from vkc_up.planners import read_pddl

    try:
        read_pddl(str(domain), str(problem))
    except PlanningError as exc:
        text = str(exc).replace(str(domain.parent) + "/", "")
        return ("differs: " if "differently" in text else "refused: ") + text[:120]
    return "agrees"


def run(timeout_s: float) -> dict:
    rows = []
    for name, domain, problem in corpus():
        cells = {p: run_one(p, domain, problem, timeout_s) for p in PLANNERS}
        fd, bfws = cells["fd"], cells["bfws"]
        agree = fd["status"] == bfws["status"]
        refused = fd["status"] == "refused"
        rows.append({"problem": name, **{p: cells[p] for p in PLANNERS}, "agree": agree,
                     "up_reading": None if refused else up_reading(domain, problem)})
    solved = {p: sum(r[p]["status"] == "solved" for r in rows) for p in PLANNERS}
    return {"timeout_s": timeout_s, "python": platform.python_version(), "rows": rows, "solved": solved,
            "problems": len(rows)}


def markdown(report: dict) -> str:
    lines = [f"PDDL corpus (unified-planning's test PDDL folders), timeout {report['timeout_s']:g} s per "
             f"solve; every plan checked by the independent simulator.", "",
             "| problem | fd | fd len | fd time (s) | bfws | bfws len | bfws time (s) | agree | UP reading |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        fd, bf = r["fd"], r["bfws"]
        if fd["status"] == "refused":
            lines.append(f"| {r['problem']} | refused: {fd['message'][:90]} | | | refused | | | "
                         f"{'yes' if r['agree'] else 'no'} | |")
            continue
        lines.append(f"| {r['problem']} | {fd['status']} | {fd['plan_length'] or ''} | {fd['time_s']:.2f} | "
                     f"{bf['status']} | {bf['plan_length'] or ''} | {bf['time_s']:.2f} | "
                     f"{'yes' if r['agree'] else 'no'} | {r['up_reading']} |")
    lines += ["", f"Solved: fd {report['solved']['fd']}, bfws {report['solved']['bfws']} of "
                  f"{report['problems']} problems."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per solve (default 60)")
    parser.add_argument("--out", type=Path, default=OUT, help="folder for the json and md files")
    args = parser.parse_args(argv)
    report = run(args.timeout)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "pddl_corpus.json").write_text(json.dumps(report, indent=1))
    text = markdown(report)
    (args.out / "pddl_corpus.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
