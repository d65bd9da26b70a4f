"""Drawer / door opening with both motion back-ends side by side (paper Fig. 5b): trajopt vs RRT-Connect.

The experiment of ``benchmarks/motion_drawer.py`` (same random starts, task plans, phases, budgets,
pre-sampled base poses for the baseline and the same row format), run once per trial with each
motion back-end on the *same* start:

* ``rrt``: OMPL RRT-Connect for free motions, closed-chain continuation for the opening
  (:class:`vkc_up.motion.actions.ActionRunner`);
* ``trajopt``: the trust-region SQP of :mod:`vkc_up.motion.trajopt` for both
  (:class:`vkc_up.motion.trajopt.backend.TrajOptPlanner`).

Methods: ``vkc`` (pick-vkc with the look-ahead grasp + place-vkc on the extended VKC) and ``baseline``
(base move to a pre-sampled base pose, arm-only reach, arm-only opening with the base fixed).
Reported per back-end, method and phase: success rate, median time, mean base / arm costs of the
successes, and the trajopt / RRT cost ratios on trials both solved.

Run: ``python benchmarks/motion_trajopt.py --task drawer --trials 10 --out benchmarks/results``
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import platform
import statistics
import sys
import time
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from vkc_up.errors import VkcError  # noqa: E402


def _motion_drawer():
    spec = importlib.util.spec_from_file_location("motion_drawer", ROOT / "benchmarks" / "motion_drawer.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MD = _motion_drawer()
BACKENDS = ("rrt", "trajopt")
METHODS = ("vkc", "baseline")


def ratios(rows: list[dict]) -> dict:
    """trajopt / rrt base and arm cost ratios (medians over trials and phases both back-ends solved)."""
    out = {}
    for method in METHODS:
        for phase in ("reach", "open"):
            by = {}
            for r in rows:
                if r["phase"] == phase and r["method"].startswith(method + "/") and r["success"]:
                    by.setdefault(r["trial"], {})[r["method"].split("/")[1]] = r
            both = [v for v in by.values() if len(v) == 2]
            if not both:
                continue
            rb = [v["trajopt"]["base_cost"] / v["rrt"]["base_cost"] for v in both if v["rrt"]["base_cost"] > 1e-6]
            ra = [v["trajopt"]["arm_cost"] / v["rrt"]["arm_cost"] for v in both if v["rrt"]["arm_cost"] > 1e-6]
            out[f"{method}-{phase}"] = {
                "trials_both_solved": len(both),
                "median_base_cost_ratio": statistics.median(rb) if rb else None,
                "median_arm_cost_ratio": statistics.median(ra) if ra else None,
                "mean_base_cost": {b: statistics.fmean([v[b]["base_cost"] for v in both]) for b in BACKENDS},
                "mean_arm_cost": {b: statistics.fmean([v[b]["arm_cost"] for v in both]) for b in BACKENDS},
            }
    return out


def merge(path: Path, rows: list[dict], meta: dict) -> tuple[list[dict], dict]:
    """Rows of the result at ``path`` with this run's methods replaced by ``rows``; meta keeps both
    runs' meta under ``runs``. Raises VkcError if there is no such result or it is for another
    task, trial count or seed."""
    if not path.is_file():
        raise VkcError(f"motion_trajopt: --merge needs an existing {path}")
    try:
        old = json.loads(path.read_text())
        om = old["meta"]
        old_rows = old["rows"]
    except (ValueError, KeyError, TypeError) as err:
        raise VkcError(f"motion_trajopt: cannot merge into {path}: {err}") from None
    for k in ("task", "trials", "seed"):
        if om.get(k) != meta[k]:
            raise VkcError(f"motion_trajopt: {path} has {k} = {om.get(k)!r}, this run {meta[k]!r}")
    tags = {r["method"] for r in rows}
    merged = [r for r in old_rows if r["method"] not in tags] + rows
    runs = [{k: v for k, v in m.items() if k != "plans"} for m in om.get("runs", [om])]
    runs.append({k: v for k, v in meta.items() if k != "plans"})
    methods = sorted({r["method"] for r in merged})
    out = {**meta, "methods": sorted({m.split("/")[0] for m in methods}), "runs": runs,
           "note": f"rows of {', '.join(sorted(tags))} from the last of meta.runs"}
    return merged, out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", choices=sorted(MD.START_RANGES), default="drawer")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--budget", type=int, default=120_000,
                   help="budget per phase in evaluations (collision checks, IK iterations, trajopt states; ~20 s of work)")
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--backends", default=",".join(BACKENDS))
    p.add_argument("--presample-budget", type=int, default=360_000, help="offline base sampling, evaluations")
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    p.add_argument("--merge", action="store_true",
                   help="replace only this run's methods in an existing result of the same task, "
                        "trials and seed in --out (e.g. a baseline re-run); the summary and ratios "
                        "are recomputed and meta.runs records each part")
    args = p.parse_args(argv)
    try:
        from vkc_up.scene.generators import get_task
        from vkc_up.tasks import plan as task_plan

        if args.trials < 1:
            raise VkcError(f"motion_trajopt: --trials must be at least 1, got {args.trials}")
        methods = [m for m in args.methods.split(",") if m]
        backends = [b for b in args.backends.split(",") if b]
        bad = [m for m in methods if m not in METHODS] + [b for b in backends if b not in BACKENDS]
        if bad:
            raise VkcError(f"motion_trajopt: unknown method/back-end {bad}")
        task = get_task(args.task)
        plans = {enc: list(task_plan(task, encoding=enc).plan) for enc in ("vkc", "conventional")}
        presampled, t_pre = None, 0.0
        if "baseline" in methods:
            presampled, t_pre = MD.presample(task, plans, args.seed, args.presample_budget)
        rows: list[dict] = []
        t_start = time.perf_counter()
        for trial in range(args.trials):
            for m in methods:
                for b in backends:
                    rows.extend(MD.run_trial(task, plans, m, trial, args.seed, args.budget, args.budget,
                                             presampled, motion=b, tag=f"{m}/{b}"))
            done = [r for r in rows if r["trial"] == trial]
            print(f"trial {trial + 1}/{args.trials}: " + ", ".join(
                f"{r['method']}-{r['phase']} {'ok' if r['success'] else 'FAIL'} {r['time_s']:.1f}s"
                for r in done), file=sys.stderr, flush=True)
        meta = {"task": args.task, "trials": args.trials, "seed": args.seed, "budget_evaluations": args.budget,
                "methods": methods, "backends": backends, "plans": plans,
                "presampled_bases": len(presampled or []), "presample_time_s": t_pre,
                "wall_time_s": time.perf_counter() - t_start, "python": platform.python_version()}
        out = Path(args.out)
        path = out / f"motion_trajopt_{args.task}.json"
        if args.merge:
            rows, meta = merge(path, rows, meta)
        result = {"meta": meta, "summary": MD.summarise(rows), "cost_ratios_trajopt_over_rrt": ratios(rows),
                  "rows": rows}
        summary = result["summary"]
        out.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(result, indent=2, default=float))
        tmp.replace(path)
        for m, d in summary.items():
            for phase in ("reach", "open"):
                if phase in d:
                    q = d[phase]
                    print(f"{m:18s} {phase:5s} success {100 * q['success_rate']:5.1f}% "
                          f"median {q['median_time_s']} s  base {q['mean_base_cost']}  arm {q['mean_arm_cost']}")
            print(f"{m:18s} failures {d['failures']}")
        print(json.dumps(result["cost_ratios_trajopt_over_rrt"], indent=1, default=float))
    except VkcError as err:
        print(f"motion_trajopt: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
