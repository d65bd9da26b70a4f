"""Picking a cube off a table in a user-style scene that gives no base poses.

A user's scene names tables and an object, not the places the robot should stand, so whole-body IK
must find the base by itself. Each trial generates such a scene from its seed: 2-3 tables (boxes, or
PyBullet's ``table/table.urdf`` with ``--pybullet-tables``) scattered in a 7 x 7 m room, a cube on the
first table at a random spot 0.1-0.5 m from one of its edges, the robot (``--robot``, default
``husky_ur5e``) at a random collision-free start, and **no base pose anywhere in the spec**. The pick ``(pick-vkc cube on_table
vkc)`` runs through :meth:`ActionRunner.execute` (IK + RRT-Connect, the default options), and the
trial records success, pick time, IK time and RRT time.

Run::

    /work/venv/bin/python benchmarks/table_pick.py --trials 20

Writes ``benchmarks/results/table_pick.json`` and ``table_pick.md`` (``--out`` folder, ``--tag`` for
the file stem): success rate and median / p90 of the pick, IK and RRT times, and every trial.

The cube's spot is drawn regardless of the robot, so some targets lie farther from every free spot
beside the table than the arm reaches with the top-down grasp (a box table reaches the floor, so
the base's 0.5 m collision cylinder keeps its centre that far beyond the edge). The pick reports
those itself ("no collision-free base pose reaches ... within R m: closest D m": R is the reach
with that approach, found by continuation, D the closest collision-free base) and fails at once;
the summary counts them as *out of reach* and gives the pick's median over all trials and over
the others (reachable, or too close to the limit to be ruled out).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: the room the tables and the robot start are drawn in (m, centred on the origin).
ROOM = 7.0
CUBE = 0.06
#: how the pick's reason starts when no collision-free base pose comes within the arm's reach.
OUT_OF_REACH = "no collision-free base pose reaches"


def _tables(rng: np.random.Generator, n: int) -> list[dict]:
    """``n`` tables, centres at least 2.4 m apart, random sizes and yaw."""
    out: list[dict] = []
    while len(out) < n:
        c = rng.uniform(-ROOM / 2 + 1.0, ROOM / 2 - 1.0, 2)
        if all(math.dist(c, t["xy"]) > 2.4 for t in out):
            out.append({"xy": (float(c[0]), float(c[1])), "yaw": float(rng.uniform(-math.pi, math.pi)),
                        "size": (float(rng.uniform(1.2, 1.8)), float(rng.uniform(0.9, 1.2)),
                                 float(rng.uniform(0.7, 0.8)))})
    return out


def _cube_spot(rng: np.random.Generator, t: dict) -> tuple[float, float, float]:
    """A point on table ``t``'s top 0.1-0.5 m from one of its edges (at most half-way across)."""
    sx, sy, _ = t["size"]
    axis = int(rng.integers(2))
    half = (sx / 2, sy / 2)
    d = float(rng.uniform(0.1, min(0.5, half[axis])))
    side = 1 if rng.uniform() < 0.5 else -1
    local = [0.0, 0.0]
    local[axis] = side * (half[axis] - d)
    local[1 - axis] = float(rng.uniform(-half[1 - axis] + 0.1, half[1 - axis] - 0.1))
    c, s = math.cos(t["yaw"]), math.sin(t["yaw"])
    return t["xy"][0] + c * local[0] - s * local[1], t["xy"][1] + s * local[0] + c * local[1], d


def _obstacle(i: int, t: dict, pybullet_tables: bool) -> dict:
    yaw = t["yaw"]
    if pybullet_tables:
        import pybullet_data

        # table/table.urdf: 1.5 x 1.0 top at 0.625 m, root at the floor
        return {"name": f"table_{i}", "model": str(Path(pybullet_data.getDataPath()) / "table" / "table.urdf"),
                "pose": {"xyz": [t["xy"][0], t["xy"][1], 0.0], "yaw": yaw}}
    return {"name": f"table_{i}", "box": list(t["size"]),
            "pose": {"xyz": [t["xy"][0], t["xy"][1], t["size"][2] / 2], "yaw": yaw}}


def scene(seed: int, pybullet_tables: bool = False, robot: str = "husky_ur5e") -> tuple[dict, float]:
    """The spec (plain data) of trial ``seed`` with ``robot`` (a shipped name or a robot file) and the
    cube's distance from its table's edge; the scene does not depend on the robot."""
    rng = np.random.default_rng(seed)
    tables = _tables(rng, int(rng.integers(2, 4)))
    if pybullet_tables:
        for t in tables:
            t["size"] = (1.5, 1.0, 0.625)
    x, y, d = _cube_spot(rng, tables[0])
    top = tables[0]["size"][2]
    from vkc_up.scene.generators import TOP_GRASP

    spec = {
        "name": f"table_pick_{seed}",
        "robot": {"model": robot, "base": [0.0, 0.0, 0.0]},
        "objects": [{"name": "cube", "kind": "rigid", "model": "cube", "params": {"size": CUBE},
                     "grasp": {"link": "cube_cube_link", "xyz": list(TOP_GRASP.xyz),
                               "quat": list(TOP_GRASP.quat)}}],
        "places": [{"name": "on_table", "pose": {"xyz": [x, y, top + CUBE / 2],
                                                 "yaw": float(rng.uniform(-math.pi, math.pi))},
                    "free_axes": ["yaw"], "support": "table_0"}],
        "obstacles": [_obstacle(i, t, pybullet_tables) for i, t in enumerate(tables)],
        "initial": {"cube": "on_table"},
        "goal": {"cube": "on_table"},
    }
    return spec, d


def _session(task, rng: np.random.Generator):
    """A session with the robot at a random collision-free start (redrawn up to 100 times)."""
    from vkc_up.motion.session import MotionSession

    for _ in range(100):
        base = (float(rng.uniform(-ROOM / 2 + 0.6, ROOM / 2 - 0.6)),
                float(rng.uniform(-ROOM / 2 + 0.6, ROOM / 2 - 0.6)), float(rng.uniform(-math.pi, math.pi)))
        s = MotionSession(task, base=base)
        if not s.world.in_collision():
            return s, base
        s.close()
    raise RuntimeError(f"{task.name}: no collision-free start found")


def trial(seed: int, pybullet_tables: bool, robot: str = "husky_ur5e") -> dict:
    """One generated scene, one pick; the figures of the result."""
    from vkc_up.motion.actions import ActionRunner
    from vkc_up.scene import TaskSpec

    data, d = scene(seed, pybullet_tables, robot)
    task = TaskSpec.from_dict(data)
    s, base = _session(task, np.random.default_rng(seed + 10_000))
    try:
        t0 = time.perf_counter()
        res = ActionRunner(s, seed=seed).execute("(pick-vkc cube on_table vkc)", strict=False)
        wall = time.perf_counter() - t0
    finally:
        s.close()
    return {"seed": seed, "edge_distance_m": round(d, 3), "start": [round(v, 3) for v in base],
            "success": bool(res.success), "out_of_reach": OUT_OF_REACH in res.reason, "pick_s": wall,
            "ik_s": _seconds(res.times.ik_s),
            "rrt_s": _seconds(res.times.path_s),
            "reason": res.reason[:300]}


def _seconds(value: float | None) -> float:
    """A search's wall time, NaN when it did not run."""
    return float("nan") if value is None else float(value)


def _stats(values: list[float]) -> dict:
    v = [x for x in values if math.isfinite(x)]
    if not v:
        return {"median": None, "p90": None}
    return {"median": float(np.median(v)), "p90": float(np.percentile(v, 90))}


def summarise(rows: list[dict], args, load: tuple[float, ...] = ()) -> dict:
    rest = [r for r in rows if not r["out_of_reach"]]
    return {"robot": args.robot, "load_average_1_5_15": [round(x, 2) for x in load], "trials": len(rows), "success_rate": sum(r["success"] for r in rows) / max(1, len(rows)),
            "out_of_reach": len(rows) - len(rest),
            "success_rate_not_out_of_reach": sum(r["success"] for r in rest) / max(1, len(rest)),
            "pick_s": _stats([r["pick_s"] for r in rows]),
            "pick_s_not_out_of_reach": _stats([r["pick_s"] for r in rest]),
            "pick_s_out_of_reach": _stats([r["pick_s"] for r in rows if r["out_of_reach"]]),
            "pick_s_successful": _stats([r["pick_s"] for r in rows if r["success"]]),
            "ik_s": _stats([r["ik_s"] for r in rows]), "rrt_s": _stats([r["rrt_s"] for r in rows]),
            "tables": "pybullet_data table/table.urdf" if args.pybullet_tables else "boxes",
            "machine": platform.platform(), "rows": rows}


def markdown(summary: dict, tag: str) -> str:
    def f(x):
        return "-" if x is None else f"{x:.2f}"

    lines = [f"# table_pick ({tag})", "",
             f"{summary['trials']} trials, robot {summary['robot']}, tables: {summary['tables']}, success "
             f"{summary['success_rate'] * 100:.0f} %; {summary['out_of_reach']} out of reach (failed at "
             f"once), success on the others {summary['success_rate_not_out_of_reach'] * 100:.0f} %; "
             f"load average (1, 5, 15 min) up to {summary['load_average_1_5_15']}", "",
             "| figure | median (s) | p90 (s) |", "|---|---|---|"]
    for key in ("pick_s", "pick_s_not_out_of_reach", "pick_s_out_of_reach", "pick_s_successful", "ik_s", "rrt_s"):
        lines.append(f"| {key} | {f(summary[key]['median'])} | {f(summary[key]['p90'])} |")
    lines += ["", "| seed | edge d (m) | ok | pick (s) | IK (s) | RRT (s) | reason |", "|---|---|---|---|---|---|---|"]
    for r in summary["rows"]:
        ok = "yes" if r["success"] else "out of reach" if r["out_of_reach"] else "no"
        lines.append(f"| {r['seed']} | {r['edge_distance_m']} | {ok} | "
                     f"{r['pick_s']:.2f} | {r['ik_s']:.2f} | {r['rrt_s']:.2f} | {r['reason'][:120]} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--seed", type=int, default=0, help="first trial's seed")
    p.add_argument("--pybullet-tables", action="store_true", help="tables from pybullet_data table.urdf")
    p.add_argument("--robot", default="husky_ur5e", help="shipped robot name or robot file (default husky_ur5e)")
    p.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    p.add_argument("--tag", default="table_pick", help="stem of the result files")
    args = p.parse_args(argv)
    rows = []
    load = os.getloadavg()  # other processes share the machine: the figures are read beside it
    for k in range(args.trials):
        rows.append(trial(args.seed + k, args.pybullet_tables, args.robot))
        r = rows[-1]
        print(f"trial {r['seed']}: {'ok' if r['success'] else 'OUT' if r['out_of_reach'] else 'FAIL'} "
              f"{r['pick_s']:.2f} s "
              f"(IK {r['ik_s']:.2f}, RRT {r['rrt_s']:.2f}) {r['reason'][:100]}", flush=True)
    summary = summarise(rows, args, tuple(max(a, b) for a, b in zip(load, os.getloadavg())))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{args.tag}.json").write_text(json.dumps(summary, indent=1))
    (out / f"{args.tag}.md").write_text(markdown(summary, args.tag))
    print("\n\n".join(markdown(summary, args.tag).split("\n\n")[1:3]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
