"""Robots × tasks: the whole pipeline (task plan, motion, timing, verification, replay) with each robot.

For every robot (default: every shipped robot, :data:`ROBOTS`) and task (``drawer``, ``door``, a
4-object ``rearrange``, the tool-use ``arena``), ``--starts`` runs from different starts: start ``k`` seeds the motion layer
with ``k``; the rearrangement generator draws its robot start and object assignment from ``k``; the
drawer and door tasks put the robot at a collision-free start drawn (with ``k``) from the random start
ranges of the drawer / door experiment (:data:`benchmarks.motion_drawer.START_RANGES`), keeping the
spec's yaw. A task the robot is refused up front for (the arena's layout for the robot,
:func:`vkc_up.robots.layout.arena_layout`, or :func:`vkc_up.pipeline.robot_swap.with_robot`: an object
wider than its hand opens) is a failed row marked ``refused`` whose reason says so; its table cell
reads "refused". A run succeeds when every action is planned, timed, verified and replayed without
collision. Recorded: success rate, median motion-planning time of the picks and of the places (over
the actions of successful runs), median base cost (m) and arm cost (rad) of a successful run.

Run: ``python benchmarks/robots.py --starts 20`` → ``benchmarks/results/robots.{json,md}``;
``--motion trajopt`` plans with trajectory optimisation instead of RRT-Connect, ``--robots`` and
``--tasks`` select (comma-separated).
``--jobs N`` runs N at a time on this machine, ``--executor dask --scheduler ADDRESS`` on a Dask
cluster: the executors of the planner sweep (``benchmarks/executors.py``). A run's outcome and costs
depend on its robot, task and start only (searches are bounded by counts), so the rows are the same
either way; wall-clock times differ.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.executors import make_executor  # noqa: E402
from benchmarks.motion_drawer import START_RANGES, sample_start  # noqa: E402
from vkc_up.errors import VkcError  # noqa: E402

ROBOTS = ("husky_ur5e", "panda", "kuka_iiwa", "erd_panda", "erd_tiago", "erd_pr2", "erd_ur5")
TASKS = ("drawer", "door", "rearrange", "arena")
REARRANGE_OBJECTS = 4


def start_task(task_name: str, robot: str, k: int):
    """The task of start ``k`` with ``robot``: its start drawn as the module docstring says."""
    from vkc_up.scene.generators import get_task
    from vkc_up.motion.session import MotionSession
    from vkc_up.pipeline.robot_swap import with_robot
    from vkc_up.scene import BasePose

    objects = REARRANGE_OBJECTS if task_name == "rearrange" else None
    task = with_robot(get_task(task_name, objects=objects, seed=k, robot=robot), robot)
    if task_name not in START_RANGES:
        return task
    with MotionSession(task) as s:
        x, y, yaw = sample_start(s, task_name, np.random.default_rng(k))
    return replace(task, robot=replace(task.robot, base=BasePose(x, y, yaw)))


def run_spec(spec: tuple) -> dict:
    """:func:`one_run` of a ``(task, robot, start, budget[, motion])`` spec (what the executors map)."""
    return one_run(*spec)


def one_run(task_name: str, robot: str, k: int, budget: int, motion: str = "rrt") -> dict:
    """One pipeline run; a row with its outcome, per-action times and costs."""
    from vkc_up.pipeline import run_task

    t0 = time.perf_counter()
    try:
        task = start_task(task_name, robot, k)
    except VkcError as err:  # the task does not fit the robot: refused before any motion
        return {"robot": robot, "task": task_name, "start": k, "success": False, "refused": True,
                "reason": str(err), "wall_s": time.perf_counter() - t0, "picks_s": [], "places_s": [],
                "base": 0.0, "arm": 0.0}
    try:
        run = run_task(task, seed=k, render=False, evaluations=budget, motion=motion)
    except VkcError as err:
        return {"robot": robot, "task": task_name, "start": k, "success": False, "reason": str(err),
                "wall_s": time.perf_counter() - t0, "picks_s": [], "places_s": [], "base": 0.0, "arm": 0.0}
    ok = run.success and all(a.verified and a.replay_collisions == 0 for a in run.actions)
    return {"robot": robot, "task": task_name, "start": k, "success": bool(ok), "reason": run.reason,
            "wall_s": time.perf_counter() - t0,
            "picks_s": [a.motion_time_s for a in run.actions if a.action.startswith("(pick")],
            "places_s": [a.motion_time_s for a in run.actions if a.action.startswith("(place")],
            "base": sum(a.base_cost for a in run.actions), "arm": sum(a.arm_cost for a in run.actions)}


def _median(values) -> float | None:
    values = list(values)
    return float(statistics.median(values)) if values else None


def summarize(rows: list[dict]) -> list[dict]:
    """Per robot × task: success over starts, median pick / place time, median base / arm cost."""
    out = []
    for robot in dict.fromkeys(r["robot"] for r in rows):
        for task in dict.fromkeys(r["task"] for r in rows):
            mine = [r for r in rows if r["robot"] == robot and r["task"] == task]
            if not mine:
                continue
            good = [r for r in mine if r["success"]]
            out.append({"robot": robot, "task": task, "starts": len(mine), "successes": len(good),
                        "refused": all(r.get("refused", False) for r in mine),
                        "pick_s": _median(t for r in good for t in r["picks_s"]),
                        "place_s": _median(t for r in good for t in r["places_s"]),
                        "base_m": _median(r["base"] for r in good), "arm_rad": _median(r["arm"] for r in good),
                        "failures": sorted({r["reason"][:160] for r in mine if not r["success"]})})
    return out


def _cell(v, fmt: str) -> str:
    return "–" if v is None else format(v, fmt)


def markdown(summary: list[dict], command: str) -> str:
    """The results table."""
    lines = ["| robot | task | success | pick (median s) | place (median s) | base cost (m) | arm cost (rad) |",
             "|---|---|---|---|---|---|---|"]
    for s in summary:
        task = f"rearrange, {REARRANGE_OBJECTS} objects" if s["task"] == "rearrange" else s["task"]
        rate = "refused" if s.get("refused") else f"{s['successes']}/{s['starts']}"
        lines.append(f"| {s['robot']} | {task} | {rate} | {_cell(s['pick_s'], '.2f')} | "
                     f"{_cell(s['place_s'], '.2f')} | {_cell(s['base_m'], '.2f')} | {_cell(s['arm_rad'], '.2f')} |")
    return "\n".join(lines) + f"\n\nRegenerate: `{command}`\n"


def _write(out: Path, rows: list[dict], args, command: str, wall_s: float) -> None:
    summary = summarize(rows)
    meta = {"command": command, "starts": args.starts, "first": args.first, "merged": list(args.merge),
            "budget_evaluations": args.budget, "motion": args.motion, "wall_s": wall_s, "runs": len(rows),
            "machine": f"{platform.machine()}, Python {platform.python_version()}"}
    (out / f"{args.name}.json").write_text(json.dumps({"meta": meta, "summary": summary, "runs": rows}, indent=1))
    (out / f"{args.name}.md").write_text(markdown(summary, command))


def run_grid(robots: list[str], tasks: list[str], starts: int, budget: int, executor, log=None,
             first: int = 0, motion: str = "rrt") -> list[dict]:
    """Every robot × task × start (``first`` .. ``first + starts - 1``) through ``executor``, one
    robot × task batch at a time (``log`` is called with the rows so far after each batch); rows in
    grid order."""
    rows: list[dict] = []
    for robot in robots:
        for task in tasks:
            batch = executor.map([(task, robot, k, budget, motion) for k in range(first, first + starts)],
                                 f"{robot} {task}")
            for r in batch:
                print(f"{robot:>10} {task:>9} start {r['start']:>2}: {'ok' if r['success'] else 'FAILED'} "
                      f"{r['wall_s']:5.1f} s {'' if r['success'] else r['reason'][:100]}", file=sys.stderr, flush=True)
            rows.extend(batch)
            if log is not None:
                log(rows)  # a cut-short sweep keeps its rows
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--starts", type=int, default=20, help="starts per robot and task (default 20)")
    p.add_argument("--first", type=int, default=0,
                   help="the first start's index (default 0): a sweep split over several runs")
    p.add_argument("--merge", nargs="*", default=[],
                   help="results JSON files of earlier sweeps whose rows are added to this one's")
    p.add_argument("--robots", default=",".join(ROBOTS), help="comma-separated robot names or files")
    p.add_argument("--tasks", default=",".join(TASKS), help=f"comma-separated, of {', '.join(TASKS)}")
    p.add_argument("--budget", type=int, default=60_000,
                   help="motion budget per attempt of an action, in evaluations (default 60000, as the demo)")
    p.add_argument("--motion", choices=("rrt", "trajopt"), default="rrt",
                   help="motion back-end: rrt (RRT-Connect, default) or trajopt (trajectory optimisation)")
    p.add_argument("--executor", choices=("local", "dask"), default="local")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (with --executor dask)")
    p.add_argument("--jobs", type=int, default=1, help="local processes (default 1)")
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    p.add_argument("--name", default="robots", help="results file stem: OUT/NAME.{json,md} (default robots)")
    args = p.parse_args(argv)
    command = "python benchmarks/robots.py " + " ".join(argv if argv is not None else sys.argv[1:])
    try:
        executor = make_executor(run_spec, args.executor, jobs=args.jobs, scheduler=args.scheduler, progress=False)
    except ValueError as err:
        p.error(str(err))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        earlier = [r for f in args.merge for r in json.loads(Path(f).read_text())["runs"]]
        rows = earlier + run_grid(args.robots.split(","), args.tasks.split(","), args.starts, args.budget,
                                  executor, first=args.first, motion=args.motion,
                                  log=lambda rows: _write(out, earlier + rows, args, command,
                                                          time.perf_counter() - t0))
    finally:
        executor.close()
    print(markdown(summarize(rows), command))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
