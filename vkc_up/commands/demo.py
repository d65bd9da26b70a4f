"""``vkc-up demo``: the whole pipeline on one task, with outputs and an animation.

Plans the task (VKC encoding), plans the motion of every action, time-parameterises and verifies
each path, replays it in an independent world with a collision report and renders the animation.

Examples::

    vkc-up demo                                   # the arena tool-use task (paper Fig. 6), out/demo-arena
    vkc-up demo --task drawer --out out/drawer
    vkc-up demo --task rearrange --objects 4 --seed 1 --timing ruckig
    vkc-up demo --task drawer --domain conventional   # base and arm planned apart
    vkc-up demo --task my_task.yaml --json
    vkc-up demo --task drawer --robot panda          # another robot (a shipped name or ROBOT.yaml)

Writes ``plan.json``, ``trajectory.json``, ``trajectory.csv``, ``summary.json`` (per-action status,
costs, times), ``recording.npz`` (for ``vkc-up view``) and ``demo.gif`` into ``--out``. Progress goes
to stderr, one line per action.

Exit status: 0 every action succeeded; 1 an action failed (its status and reason are in
summary.json and printed); 2 bad input (one line; nothing is written): an unknown task or robot, a
scene file naming a missing URDF, a goal the scene cannot satisfy, an output folder that cannot be written.
"""

from __future__ import annotations

import argparse
import sys

from vkc_up.commands._common import emit_json, created_folder_removed_on_error, positive_float, positive_int, seed_int

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "run the whole pipeline on a task (default: the arena tool-use task) and render it"

_TASKS_HELP = "arena (default), drawer, door, rearrange, or a task spec PATH.yaml"


def _progress(total_ref: list, stage: str):
    def show(rec) -> None:
        n = total_ref[0]
        w = len(str(n))
        if stage == "motion":
            extra = f" after {rec.backtracks} re-planned pick(s)" if rec.backtracks else ""
            msg = f"{'planned' if rec.status == 'planned' else 'FAILED'}{extra}"
            text = f"[{rec.index:>{w}}/{n}] motion {msg:<8} {rec.motion_time_s:5.1f} s  {rec.action}"
            if rec.status == "failed":
                text += f"\n{' ' * (2 * w + 3)} {rec.reason}"
        else:
            text = f"[{rec.index:>{w}}/{n}] {rec.line()}"
        print(text, file=sys.stderr, flush=True)

    return show


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from vkc_up.motion.budget import MotionBudget
    from vkc_up.pipeline import MotionStage, PipelineOptions, RenderStage, TimingStage, execute, prepare

    out = args.out or str(Path("out") / f"demo-{Path(str(args.task)).stem}")
    total = [0]
    opts = PipelineOptions(encoding=args.domain, seed=args.seed,
                           motion=MotionStage(backend=args.motion, budget=MotionBudget(
                               evaluations=args.budget, time_limit_s=args.time_limit)),
                           timing=TimingStage(method=args.timing),
                           render=RenderStage(enabled=not args.no_render), execution_process=True,
                           progress=_progress(total, "exec"), motion_progress=_progress(total, "motion"))
    with created_folder_removed_on_error(out):
        prep = prepare(args.task, opts, out, objects=args.objects, task_seed=args.seed, robot=args.robot)
        total[0] = len(prep.plan.plan)
        print(f"task {prep.task.name}: {total[0]} actions planned by {prep.plan.planner} "
              f"in {prep.plan_time_s:.1f} s; planning motions ...", file=sys.stderr, flush=True)
        run_ = execute(prep)
    if args.json:
        emit_json(run_.to_dict())
    else:
        t = run_.times
        state = "succeeded" if run_.success else f"FAILED: {run_.reason}"
        print(f"task {run_.task}: {sum(a.ok for a in run_.actions)}/{len(run_.actions)} actions, {state}")
        # timing, replay and render run in the execution child beside the motion planning, so their
        # times overlap the motion's and do not add up to the total
        print(f"time {t.get('total', 0):.1f} s (plan {t.get('plan', 0):.1f}, motion {t.get('motion', 0):.1f}; "
              f"beside the motion: timing {t.get('timing', 0):.1f}, replay {t.get('replay', 0):.1f}, "
              f"render {t.get('render', 0):.1f}; record {t.get('record', 0):.1f}); "
              f"{run_.trajectory_duration_s:.1f} s of timed motion")
        print(f"outputs in {prep.out}: " + ", ".join(Path(p).name for p in run_.outputs.values()))
    return 0 if run_.success else 1


def register(subparsers) -> None:
    from vkc_up.domains import ENCODINGS
    from vkc_up.motion.budget import MotionBudget

    p = subparsers.add_parser(
        "demo", help=HELP,
        description=__doc__.split("\n\n")[0].replace("``", ""),
        epilog="Exit status 0 success, 1 an action failed (see summary.json), 2 bad input.")
    p.add_argument("--task", default="arena", metavar="TASK", help=_TASKS_HELP)
    p.add_argument("--robot", default=None, metavar="ROBOT",
                   help="run the task with this robot: a shipped name (e.g. panda, kuka_iiwa) or a robot "
                        "file ROBOT.yaml (default: the task's own)")
    p.add_argument("--objects", type=positive_int, default=None, metavar="M",
                   help="number of objects (rearrange only; default 8)")
    p.add_argument("--out", default=None, metavar="DIR", help="output folder (default out/demo-TASK)")
    p.add_argument("--domain", choices=ENCODINGS, default="vkc",
                   help="task encoding (default vkc; conventional: move / pick / place / open / close)")
    p.add_argument("--motion", choices=("rrt", "trajopt"), default="rrt",
                   help="motion planner (default rrt)")
    p.add_argument("--timing", choices=("toppra", "ruckig"), default="toppra",
                   help="time parameterisation (default toppra)")
    p.add_argument("--seed", type=seed_int, default=0, metavar="S",
                   help="random seed of the motion layer and the task generator (default 0)")
    p.add_argument("--budget", type=positive_int, default=MotionBudget.evaluations, metavar="N",
                   help="motion-planning budget per attempt of an action, in evaluations: collision "
                        "checks, IK iterations and trajopt collision queries (a count, so the seed "
                        f"decides the run; default {MotionBudget.evaluations}, about 10 s of work)")
    p.add_argument("--time-limit", type=positive_float, default=None, metavar="SEC",
                   help="wall-clock cap of the motion planning: when it passes the run stops with status "
                        "timeout (default: none); it never changes which path is found")
    p.add_argument("--no-render", action="store_true", help="do not render the animation")
    p.add_argument("--json", action="store_true", help="print summary.json's content on stdout")
    p.set_defaults(func=run, uses_physics=True)
