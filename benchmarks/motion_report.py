"""Markdown tables of the motion benchmark results (``motion_trajopt_<task>.json``).

``python benchmarks/motion_report.py [--results benchmarks/results] [--tasks door,drawer]`` prints, per
task, one row per method / back-end (success and median time of the reach and the opening, task
success, mean base / arm costs) and the trajopt ÷ RRT-Connect cost ratios, so that
``benchmarks/README.md`` shows tables generated from the committed JSON rather than copied numbers.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _pct(x) -> str:
    return "–" if x is None else f"{100 * x:.0f} %"


def _secs(phase: dict) -> str:
    t, c = phase.get("median_time_s"), phase.get("median_cpu_s")
    if t is None:
        return "–"
    return f"{t:.2f} s ({c:.2f} s)" if c is not None else f"{t:.2f} s"


def _costs(phase: dict) -> str:
    b, a = phase.get("mean_base_cost"), phase.get("mean_arm_cost")
    if b is None or a is None:
        return "–"
    return f"{b:.2f} m / {a:.2f} rad"


def task_table(result: dict, label: str | None = None) -> list[str]:
    """The method × back-end table of one task's result (``label``: the result's name, default the task)."""
    meta = result["meta"]
    per_phase = f"{meta['budget_evaluations']} evaluations" if "budget_evaluations" in meta else f"{meta['budget_s']:g} s"
    rows = [f"**{label or meta['task']}** ({meta['trials']} trials, {per_phase} per phase, "
            f"seed {meta['seed']})",
            "",
            "| method / back-end | reach | reach median (CPU) | open | open median (CPU) | task "
            "| base / arm cost, reach | base / arm cost, open |",
            "|---|---|---|---|---|---|---|---|"]
    for key in sorted(result["summary"], key=lambda k: (not k.startswith("vkc"), k)):
        s = result["summary"][key]
        r, o = s["reach"], s["open"]
        rows.append(f"| {key} | {_pct(r['success_rate'])} | {_secs(r)} | {_pct(o['success_rate'])} | {_secs(o)} "
                    f"| {_pct(s['task_success_rate'])} | {_costs(r)} | {_costs(o)} |")
    rows.append("")
    ratios = result.get("cost_ratios_trajopt_over_rrt") or {}
    parts = []
    for phase, v in ratios.items():
        if not v.get("trials_both_solved"):
            continue
        b, a = v.get("median_base_cost_ratio"), v.get("median_arm_cost_ratio")
        fb = "–" if b is None else f"{b:.2f}"
        fa = "–" if a is None else f"{a:.2f}"
        parts.append(f"{phase} base {fb}, arm {fa} ({v['trials_both_solved']})")
    if parts:
        rows.append("Cost ratios trajopt ÷ RRT-Connect (medians over trials both solved): " + "; ".join(parts) + ".")
        rows.append("")
    fails = {k: s.get("failures") for k, s in result["summary"].items() if s.get("failures")}
    if fails:
        rows.append("Failures: " + "; ".join(f"{k}: " + ", ".join(f"{r} ×{n}" for r, n in v.items())
                                             for k, v in fails.items()) + ".")
        rows.append("")
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", default=str(ROOT / "benchmarks" / "results"))
    p.add_argument("--tasks", default="door,drawer",
                   help="results to show: motion_trajopt_<NAME>.json for each NAME (default door,drawer)")
    a = p.parse_args(argv)
    out = []
    for task in a.tasks.split(","):
        path = Path(a.results) / f"motion_trajopt_{task}.json"
        try:
            result = json.loads(path.read_text())
        except (OSError, ValueError) as err:
            print(f"motion_report: cannot read {path}: {err}", file=sys.stderr)
            return 2
        out += task_table(result, task)
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
