"""Warm ``vkc_up.plan(task)`` in the Python API: wall and CPU per call, plan check included.

A long-running application builds and solves many tasks in one process; this measures that case: the
task spec is generated once, ``vkc_up.plan(task)`` runs ``--warm-up`` times untimed (imports, the
first call's caches), then ``--runs`` times, each call timed end to end (problem build, grounding,
search, mapping the plan back and checking it). Reports the medians of wall and CPU seconds and of the
reported ``time_total_s`` and ``time_validate_s``, with the load average before and after. Writes
``results/api_plan.json`` (``--name`` changes the stem) and prints one Markdown table row per m.

Usage: ``python benchmarks/api_plan.py [--objects 16,64] [--runs 21]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

OUT = Path(__file__).parent / "results"


def measure(m: int, runs: int, warm_up: int, planner: str) -> dict:
    import vkc_up
    from vkc_up.scene.generators import rearrange

    task = rearrange(m, seed=0)
    for _ in range(warm_up):
        vkc_up.plan(task, planner=planner)
    wall, cpu, total, check = [], [], [], []
    for _ in range(runs):
        c0, t0 = time.process_time(), time.perf_counter()
        res = vkc_up.plan(task, planner=planner)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        if not res.solved:
            raise SystemExit(f"m = {m}: {res.status} {res.message}")
        total.append(res.stats.time_total_s)
        check.append(res.stats.time_validate_s)
    med = statistics.median
    return {"m": m, "planner": planner, "runs": runs, "wall_s": med(wall), "cpu_s": med(cpu),
            "time_total_s": med(total), "time_validate_s": med(check), "plan_length": len(res.plan)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", default="16", help="comma-separated m (default 16)")
    parser.add_argument("--runs", type=int, default=21, help="timed calls per m (default 21)")
    parser.add_argument("--warm-up", type=int, default=3, help="untimed calls first (default 3)")
    parser.add_argument("--planners", default="bfws,bfws:local=false", help="comma-separated planners")
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--name", default="api_plan")
    args = parser.parse_args(argv)
    load_before = os.getloadavg()
    rows = [measure(int(m), args.runs, args.warm_up, p)
            for m in args.objects.split(",") for p in args.planners.split(",")]
    result = {"load_before": load_before, "load_after": os.getloadavg(), "rows": rows}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{args.name}.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(f"load average {load_before[0]:.1f} before, {result['load_after'][0]:.1f} after; medians of "
          f"{args.runs} warm calls\n")
    print("| m | planner | wall | CPU | time_total_s | time_validate_s |\n|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['m']} | `{r['planner']}` | {r['wall_s'] * 1e3:.1f} ms | {r['cpu_s'] * 1e3:.1f} ms | "
              f"{r['time_total_s'] * 1e3:.1f} ms | {r['time_validate_s'] * 1e3:.1f} ms |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
