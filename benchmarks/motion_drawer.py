"""Drawer / door opening experiment (paper Section V-B, Fig. 5): VKC vs the non-VKC baseline.

Each trial puts the robot at a random collision-free start (as the authors' benchmark env 2
draws ``x = u, y = 5u'``; env 1 adapted to our smaller room, see ``START_RANGES``), keeps the start
yaw of the task spec, plans the task with the task planner in both encodings and instantiates the
plans at the motion level with the same IK, RRT-Connect and closed-chain continuation:

* **VKC**: ``(pick-vkc o o_closed vkc)`` = *reach* (whole-body IK + RRT-Connect on the 9-DoF VKC),
  ``(place-vkc o o_opened vkc)`` = *open* (closed-chain continuation on the extended VKC);
* **baseline**: ``(move base_start base_o_closed)`` + the arm's reach to the handle = *reach* (base
  pose sampled with the same IK, base planned alone, then the arm alone), the arm-only closed-chain
  continuation with the base fixed = *open*.

Every phase gets the same budget in evaluations (60,000 by default, about 10 s of work on a quiet
2-core machine; ``--paper-budgets`` scales the paper's 5 min reach / 50 s open the same way): a
count, so a trial's outcome does not depend on the machine's load. Success, time, base cost (L1 of the base x, y path) and arm cost (L1 of
the six arm joints) are recorded per phase, as the authors' benchmark rows do.

Run: ``vkc-up bench motion --task drawer --trials 50 --out benchmarks/results``
(or ``python benchmarks/motion_drawer.py ...``).
"""

from __future__ import annotations

import argparse
import csv
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from vkc_up.errors import MotionError, VkcError  # noqa: E402

def _time_phase(row: dict, res_list, session, limits_before: dict, method: str) -> None:
    """Time-parameterise (TOPPRA or Ruckig) and verify the paths of a successful phase; add the outcome
    (``timing_ok``, ``trajectory_s``, ``timing_reason``) to its row. The limits are the chain's as they
    were when the paths were planned (before an attach or detach changed it)."""
    if method == "none" or not row["success"]:
        return
    from vkc_up.errors import TimingError
    from vkc_up.pipeline import TimingStage
    from vkc_up.timing import LimitDefaults, build_limits, time_actions

    src = {**limits_before, **session.vkc.limits()}
    d = TimingStage()  # the demo's acceleration / jerk bounds for joints whose URDF has none
    try:
        names = sorted({n for r in res_list for n in r.joint_names})
        lim = build_limits(names, urdf=src, base_joints=session.base_joints,
                           defaults=LimitDefaults(acceleration=d.acceleration, jerk=d.jerk))
        segs = time_actions(list(res_list), lim, method=method)
        row.update(timing_ok=True, trajectory_s=sum(float(g.trajectory.duration) for g in segs),
                   timing_reason="")
    except TimingError as err:
        row.update(timing_ok=False, trajectory_s=None, timing_reason=str(err))


#: Random start ranges per task: (x0, dx, y0, dy): x = x0 + dx*u, y = y0 + dy*u' (u, u' ~ U[0, 1]).
#: drawer: the authors' env 2 (x = u, y = 5u). door: their env 1 draws x = -0.5 - 2u, y = 6(u - 0.5)
#: in a 10 m room whose south wall is at x = -5; our room is x in [0, 5], so x = 0.5 + 2u, y = 5(u - 0.5).
START_RANGES = {"drawer": (0.0, 1.0, 0.0, 5.0), "door": (0.5, 2.0, -2.5, 5.0)}
METHODS = ("vkc", "baseline", "baseline-online", "vkc-reach")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``vkc-up bench motion``."""
    p.add_argument("--task", choices=sorted(START_RANGES), default="drawer")
    p.add_argument("--trials", type=int, default=50)
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    p.add_argument("--motion", choices=("rrt", "trajopt"), default="rrt",
                   help="motion back-end: RRT-Connect + continuation, or trajectory optimisation")
    p.add_argument("--timing", choices=("toppra", "ruckig", "none"), default="toppra",
                   help="time-parameterise and verify every planned path (default toppra)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--budget", type=int, default=60_000,
                   help="budget per phase in evaluations (collision checks, IK iterations; ~10 s of work)")
    p.add_argument("--paper-budgets", action="store_true",
                   help="the paper's 5 min reach, 50 s open, as 1,800,000 / 300,000 evaluations")
    p.add_argument("--methods", default=",".join(METHODS),
                   help="comma list of vkc, baseline (base poses pre-sampled offline), "
                        "baseline-online (base pose sampled inside the reach budget), vkc-reach "
                        "(the VKC pick alone, no look-ahead: whole-body IK + RRT-Connect)")
    p.add_argument("--presample-budget", type=int, default=720_000,
                   help="offline budget (evaluations) for the baseline's pre-sampled base poses")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--no-plot", action="store_true")


def sample_start(session, task_name: str, rng: np.random.Generator, tries: int = 1000):
    """A collision-free start base (x, y, spec yaw) from the task's range."""
    x0, dx, y0, dy = START_RANGES[task_name]
    yaw = session.task.robot.base.yaw
    saved = session.world.get_q(session.body)
    try:
        for _ in range(tries):
            x, y = x0 + dx * rng.uniform(), y0 + dy * rng.uniform()
            session.world.set_q(session.body, dict(zip(session.base_joints, (x, y, yaw))))
            if not session.world.in_collision():
                return (float(x), float(y), float(yaw))
    finally:
        session.world.set_q(session.body, saved)
    raise MotionError(f"no collision-free start in {tries} samples for task {task_name!r}")


def _phase(trial, method, phase, res_list, start, budget, cpu_s=None):
    ok = all(r.success for r in res_list)
    reasons = "; ".join(r.reason for r in res_list if r.reason)
    det = {}
    for r in res_list:
        facts = {"ik_time_s": r.times.ik_s, "rrt_time_s": r.times.path_s,
                 "continuation_time_s": r.times.continuation_s, "planned_by": r.search.planned_by,
                 "lookahead_time_s": r.times.lookahead_s, "lookahead_used": r.search.lookahead_used}
        for k, val in facts.items():
            if val is not None:
                det[k] = det.get(k, 0.0) + val if isinstance(val, float) else val
    return {
        "trial": trial, "method": method, "phase": phase, "success": ok,
        "time_s": sum(r.time_s for r in res_list),
        "base_cost": sum(r.base_cost for r in res_list) if ok else -1.0,
        "arm_cost": sum(r.arm_cost for r in res_list) if ok else -1.0,
        "max_grasp_error_m": (res_list[-1].max_grasp_error or (None, None))[0] if ok else None,
        "max_grasp_error_rad": (res_list[-1].max_grasp_error or (None, None))[1] if ok else None,
        "budget_evaluations": budget, "start_x": start[0], "start_y": start[1], "start_yaw": start[2],
        "reason": reasons, "cpu_s": cpu_s, **{k: v for k, v in det.items()},
    }


def presample(task, plans, seed: int, budget: int) -> tuple[list, float]:
    """The baseline's pre-sampled base poses (offline, as the conventional encoding assumes)."""
    from vkc_up.motion.actions import ActionRunner, MotionOptions, parse_action
    from vkc_up.motion.kinds.conventional import presample_bases
    from vkc_up.motion.session import MotionSession

    _, args = parse_action(plans["conventional"][0])
    t0 = time.perf_counter()
    with MotionSession(task) as s:
        runner = ActionRunner(s, MotionOptions(strict=False), seed=seed)
        pre = presample_bases(runner, args[1], budget=budget)
    return drivable(task, pre, seed), time.perf_counter() - t0


def drivable(task, pre: list, seed: int, cap: int = 12_000) -> list:
    """The pre-sampled base poses the base, with the arm as at the start, drives to from a start of
    the task's range within ``cap`` evaluations of RRT-Connect (all of them if none does).

    Offline sampling checks that the arm alone can grasp and open from a pose, not that the robot
    can get there: a pose turned diagonally in the corridor between the tables may have no base
    path from the trials' starts at all, and trials spent driving to it would measure the sampler,
    not the planners.
    """
    from vkc_up.motion.actions import ActionRunner, MotionOptions
    from vkc_up.motion.session import MotionSession

    if not pre:
        return pre
    probe = MotionSession(task)
    start = sample_start(probe, task.name, np.random.default_rng([seed, 1 << 20]))
    probe.close()
    keep = []
    with MotionSession(task, base=start) as s:
        runner = ActionRunner(s, MotionOptions(strict=False), seed=seed)
        base = s.base_joints
        cur = s.vkc.q
        for plan in pre:
            goal = {n: plan.grasp[n] for n in base}
            ctx = runner.context()
            res = ctx.plan_to(base, [goal], ctx.start(), ctx.base_bounds(cur, [goal]), cap=cap)
            if res.success:
                keep.append(plan)
    print(f"presampled {len(pre)} base poses, {len(keep)} drivable from a start in {cap} evaluations",
          file=sys.stderr)
    return keep or pre


def run_trial(task, plans, method: str, trial: int, seed: int, reach_budget: int,
              open_budget: int, presampled: list | None = None, motion: str = "rrt",
              tag: str | None = None, timing: str = "none") -> list[dict]:
    """One trial of one method: reach then open. Returns two phase rows.

    Args:
        motion: the motion back-end, ``rrt`` (RRT-Connect + closed-chain continuation) or ``trajopt``
            (:mod:`vkc_up.motion.trajopt`), through :func:`vkc_up.motion.trajopt.backend.make_runner`.
        tag: the ``method`` written in the rows (default ``method``), e.g. ``vkc/trajopt``.
        timing: ``toppra`` / ``ruckig``: time and verify each successful phase's paths (outside the
            phase's measured time); ``none``: do not.
    """
    from vkc_up.motion.actions import MotionOptions
    from vkc_up.motion.budget import MotionBudget
    from vkc_up.motion.session import MotionSession
    from vkc_up.motion.trajopt.backend import make_runner

    rng = np.random.default_rng([seed, trial])
    probe = MotionSession(task)
    start = sample_start(probe, task.name, rng)
    probe.close()
    with MotionSession(task, base=start) as s:
        opts = MotionOptions(budget=MotionBudget(evaluations=reach_budget), strict=False,
                             lookahead=method != "vkc-reach")
        runner = make_runner(s, motion, opts, seed=int(rng.integers(1 << 31)))
        trial_ = _Trial(runner, trial, tag or method, start, reach_budget, open_budget, timing)
        if method in ("vkc-reach", "vkc"):
            return trial_.vkc(plans["vkc"], open_phase=method == "vkc")
        return trial_.conventional(plans["conventional"], presampled if method == "baseline" else None)


class _Trial:
    """The phases of one trial on one runner; each phase's row measured as the authors' rows are."""

    def __init__(self, runner, trial: int, name: str, start, reach_budget: int,
                 open_budget: int, timing: str) -> None:
        self.runner, self.trial, self.name, self.start = runner, trial, name, start
        self.reach_budget, self.open_budget, self.timing = reach_budget, open_budget, timing
        self.rows: list[dict] = []

    def measure(self, phase: str, budget: int, run) -> list:
        """Run ``run() -> [ActionResult]`` as one phase row (CPU time measured, paths timed)."""
        s = self.runner.session
        before = dict(s.vkc.limits())
        c0 = time.process_time()
        parts = run()
        self.rows.append(_phase(self.trial, self.name, phase, parts, self.start, budget,
                                time.process_time() - c0))
        _time_phase(self.rows[-1], parts, s, before, self.timing)
        return parts

    def with_budget(self, budget: int) -> None:
        from dataclasses import replace

        o = self.runner.options
        self.runner.options = replace(o, budget=replace(o.budget, evaluations=int(budget)))

    def vkc(self, plan, open_phase: bool) -> list[dict]:
        """``pick-vkc`` (with the look-ahead when the open phase follows), then ``place-vkc``."""
        pick, place = plan
        if not open_phase:
            self.measure("reach", self.reach_budget, lambda: [self.runner.execute(pick)])
            return self.rows
        (r1,) = self.measure("reach", self.reach_budget,
                             lambda: [self.runner.execute(pick, next_action=place)])
        if r1.success:
            self.with_budget(self.open_budget)
            self.measure("open", self.open_budget, lambda: [self.runner.execute(place)])
        else:
            self.rows.append(_not_run(self.trial, self.name, self.start, self.open_budget))
        return self.rows

    def conventional(self, plan, presampled: list | None) -> list[dict]:
        """``move`` + the arm's reach to the handle in one reach phase, then the arm-only opening."""
        from vkc_up.motion.kinds.open_close import operate_arm, reach_handle

        move, operate = plan
        runner = self.runner
        obj = runner.session.object_spec(runner.session.task.objects[0].name)
        if presampled:
            runner.handoff.baseline.presampled = {move.split()[2].rstrip(")"): presampled}

        def reach() -> list:
            t0 = runner.start()
            parts = [runner.execute(move)]
            if parts[0].success:
                self.with_budget(max(300, self.reach_budget - t0.spent()))
                ctx = runner.context()
                parts.append(reach_handle(ctx, "(reach " + obj.name + ")", obj, ctx.start()))
            return parts

        parts = self.measure("reach", self.reach_budget, reach)
        if all(p.success for p in parts):
            self.with_budget(self.open_budget)
            ctx = runner.context()
            goal = ctx.local_state(operate, obj, operate.split()[3]).value
            self.measure("open", self.open_budget, lambda: [
                operate_arm(runner.context(), operate, obj, goal, runner.start())])
        else:
            self.rows.append(_not_run(self.trial, self.name, self.start, self.open_budget))
        return self.rows


def _not_run(trial, method, start, budget):
    return {"trial": trial, "method": method, "phase": "open", "success": False, "time_s": -1.0,
            "base_cost": -1.0, "arm_cost": -1.0, "max_grasp_error_m": None,
            "max_grasp_error_rad": None, "budget_evaluations": budget, "start_x": start[0],
            "start_y": start[1], "start_yaw": start[2], "reason": "not run (reach failed)"}


def summarise(rows: list[dict]) -> dict:
    """Per method and phase: success rate, median / mean time, mean costs of successes."""
    out = {}
    for method in sorted({r["method"] for r in rows}):
        out[method] = {}
        for phase in ("reach", "open"):
            sel = [r for r in rows if r["method"] == method and r["phase"] == phase]
            if not sel:
                continue
            ok = [r for r in sel if r["success"]]
            times = [r["time_s"] for r in sel if r["time_s"] >= 0]
            out[method][phase] = {
                "trials": len(sel), "successes": len(ok),
                "success_rate": len(ok) / len(sel) if sel else 0.0,
                "median_time_s": statistics.median(times) if times else None,
                "median_time_success_s": statistics.median([r["time_s"] for r in ok]) if ok else None,
                "median_cpu_s": statistics.median([r["cpu_s"] for r in sel if r.get("cpu_s") is not None])
                if any(r.get("cpu_s") is not None for r in sel) else None,
                "mean_base_cost": statistics.fmean([r["base_cost"] for r in ok]) if ok else None,
                "mean_arm_cost": statistics.fmean([r["arm_cost"] for r in ok]) if ok else None,
            }
            timed = [r for r in ok if "timing_ok" in r]
            if timed:  # share of successful phases whose paths were timed and passed verification
                out[method][phase]["timing_verified_rate"] = sum(r["timing_ok"] for r in timed) / len(timed)
            if phase == "reach" and ok and any("rrt_time_s" in r for r in ok):
                ikrrt = [r.get("ik_time_s", 0.0) + r.get("rrt_time_s", 0.0) for r in ok]
                out[method][phase]["median_ik_plus_rrt_s"] = statistics.median(ikrrt)
        both = [t for t in {r["trial"] for r in rows if r["method"] == method}
                if all(r["success"] for r in rows if r["method"] == method and r["trial"] == t)]
        out[method]["task_success_rate"] = len(both) / max(1, len({r["trial"] for r in rows
                                                                    if r["method"] == method}))
        fails: dict[str, int] = {}
        for r in rows:
            if r["method"] == method and not r["success"] and r["reason"] != "not run (reach failed)":
                key = r["phase"] + ": " + _reason_class(r["reason"])
                fails[key] = fails.get(key, 0) + 1
        out[method]["failures"] = fails
    return out


def _reason_class(reason: str) -> str:
    for key in ("no IK", "no base pose", "no path", "start in collision", "goal in collision",
                "constraint violated", "timeout", "time limit", "chain"):
        if key in reason:
            return key
    return reason[:40]


def plot(rows: list[dict], summary: dict, path: Path, title: str) -> None:
    """Fig. 5b-like figure: success rates per phase, base and arm costs of the successful trials."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = list(summary)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    width = 0.35
    for k, phase in enumerate(("reach", "open")):
        vals = [100 * summary[m][phase]["success_rate"] if phase in summary[m] else 0.0
                for m in methods]
        axes[0].bar(np.arange(len(methods)) + (k - 0.5) * width, vals, width, label=phase)
    axes[0].set_xticks(range(len(methods)), methods, fontsize=8, rotation=20)
    axes[0].set_ylabel("success rate (%)")
    axes[0].set_ylim(0, 105)
    axes[0].legend()
    for ax, key, label in ((axes[1], "base_cost", "base cost (m, L1)"),
                           (axes[2], "arm_cost", "arm cost (rad, L1)")):
        data, labels = [], []
        for m in methods:
            for phase in ("reach", "open"):
                vals = [r[key] for r in rows if r["method"] == m and r["phase"] == phase
                        and r["success"]]
                if vals:
                    data.append(vals)
                    labels.append(f"{m} {phase}")
        if data:
            ax.boxplot(data)
            ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=7, rotation=35, ha="right")
        ax.set_ylabel(label)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run_from_args(args: argparse.Namespace) -> dict:
    """Run the experiment and write CSV, JSON and PNG into ``args.out``."""
    from vkc_up.scene.generators import get_task
    from vkc_up.tasks import plan as task_plan

    if args.trials < 1:
        raise VkcError(f"bench motion: --trials must be at least 1, got {args.trials}")
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    bad = [m for m in methods if m not in METHODS]
    if bad:
        raise VkcError(f"bench motion: unknown method(s) {bad} (have {', '.join(METHODS)})")
    reach_b, open_b = (1_800_000, 300_000) if args.paper_budgets else (args.budget, args.budget)
    task = get_task(args.task)
    plans = {}
    for enc in ("vkc", "conventional"):
        res = task_plan(task, encoding=enc)
        if not res.plan or len(res.plan) != 2:
            raise VkcError(f"bench motion: the {enc} plan of {args.task!r} is {res.plan!r}, "
                           "expected two actions (reach, open)")
        plans[enc] = list(res.plan)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    presampled, t_pre = None, 0.0
    if "baseline" in methods:  # offline, as the conventional encoding assumes
        presampled, t_pre = presample(task, plans, args.seed, args.presample_budget)
        if not args.json:
            print(f"baseline: {len(presampled)} base poses pre-sampled in {t_pre:.1f} s",
                  file=sys.stderr, flush=True)
    t_start = time.perf_counter()
    for trial in range(args.trials):
        for m in methods:
            rows.extend(run_trial(task, plans, m, trial, args.seed, reach_b, open_b, presampled,
                                  motion=args.motion, timing=args.timing))
        if not args.json:
            done = [r for r in rows if r["trial"] == trial]
            print(f"trial {trial + 1}/{args.trials}: " + ", ".join(
                f"{r['method']}-{r['phase']} {'ok' if r['success'] else 'FAIL'} {r['time_s']:.2f}s"
                for r in done), file=sys.stderr, flush=True)
    wall = time.perf_counter() - t_start
    summary = summarise(rows)
    stem = f"motion_{args.task}"
    with open(out / f"{stem}.csv", "w", newline="") as fh:
        keys = sorted({k for r in rows for k in r}, key=lambda k: (k not in rows[0], k))
        wr = csv.DictWriter(fh, fieldnames=keys)
        wr.writeheader()
        wr.writerows(rows)
    meta = {"task": args.task, "trials": args.trials, "seed": args.seed, "motion": args.motion,
            "timing": args.timing,
            "budgets_evaluations": {"reach": reach_b, "open": open_b}, "methods": methods,
            "plans": plans, "wall_time_s": wall, "presampled_bases": len(presampled or []),
            "presample_time_s": t_pre, "python": platform.python_version(),
            "machine": platform.machine(), "start_range": START_RANGES[args.task]}
    result = {"meta": meta, "summary": summary, "rows": rows}
    (out / f"{stem}.json").write_text(json.dumps(result, indent=2, default=float))
    if not args.no_plot:
        plot(rows, summary, out / f"{stem}.png",
             f"{args.task}: {args.trials} trials, {reach_b} reach / {open_b} open evaluations")
    result["json_only"] = args.json
    return result


def print_headline(result: dict) -> None:
    """One line per method and phase (or the summary JSON with ``--json``)."""
    if result.get("json_only"):
        json.dump({"meta": result["meta"], "summary": result["summary"]}, sys.stdout, indent=2,
                  default=float)
        sys.stdout.write("\n")
        return
    meta = result["meta"]
    print(f"{meta['task']}: {meta['trials']} trials, budgets {meta['budgets_evaluations']}, "
          f"wall {meta['wall_time_s']:.0f} s")
    for m, d in result["summary"].items():
        for phase in ("reach", "open"):
            if phase not in d:
                continue
            p = d[phase]
            t = p["median_time_success_s"]
            bc, ac = p["mean_base_cost"], p["mean_arm_cost"]
            extra = ""
            if "median_ik_plus_rrt_s" in p:
                extra = f"  median IK+RRT {p['median_ik_plus_rrt_s']:.2f} s"
            print(f"  {m:9s} {phase:5s} success {100 * p['success_rate']:5.1f}%  "
                  f"median time {t if t is None else round(t, 2)} s  "
                  f"base {bc if bc is None else round(bc, 2)} m  arm {ac if ac is None else round(ac, 2)} rad"
                  + extra)
        print(f"  {m:9s} task  success {100 * d['task_success_rate']:5.1f}%  failures {d['failures']}")


def main(argv: list[str] | None = None) -> int:
    if argv is None and len(sys.argv) == 3 and sys.argv[1] == "--replot":
        replot(sys.argv[2])
        return 0
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(p)
    args = p.parse_args(argv)
    try:
        print_headline(run_from_args(args))
    except VkcError as err:
        print(f"motion_drawer: error: {err}", file=sys.stderr)
        return 2
    return 0



def replot(json_path: str) -> None:
    """Redraw the PNG of a results JSON (``python benchmarks/motion_drawer.py --replot FILE``)."""
    d = json.loads(Path(json_path).read_text())
    m = d["meta"]
    b = m["budgets_evaluations"]
    plot(d["rows"], d["summary"], Path(json_path).with_suffix(".png"),
         f"{m['task']}: {m['trials']} trials, {b['reach']} reach / {b['open']} open evaluations")


if __name__ == "__main__":
    sys.exit(main())
