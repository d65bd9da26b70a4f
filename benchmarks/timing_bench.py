"""Timing benchmark (issue 7): TOPPRA and Ruckig on a 100-waypoint 10-DoF path.

Targets: TOPPRA median ≤ 50 ms; Ruckig over the same trajectory at 100 Hz ≤ 50 ms.

Measured, each over ``--repeats`` runs after one warm-up (wall-clock medians; the machine is shared,
so the load average is recorded with the results):

* ``toppra_solve``: TOPPRA on the path (spline, grid, reachability solve, 100 Hz sampling) — no checks;
* ``toppra_total``: :func:`vkc_up.timing.parameterize` with ``method="toppra"`` (validation,
  densification, TOPPRA, 1 kHz verification);
* ``ruckig``: the Ruckig calls over the trajectory at 100 Hz (state to state, a knot every
  ``RuckigOptions.knot_stride`` periods);
* ``ruckig_total``: ``parameterize(method="ruckig")`` (jerk-bounded TOPPRA reference, Ruckig, exact
  evaluation tables, 1 kHz verification).

It also compares ways of using Ruckig on the same path (the choice documented in
vkc_up/timing/ruckig_backend.py): the online generator (``Ruckig.update`` each cycle with the next
TOPPRA sample as target) and knot-to-knot following at several knot strides, by compute time,
duration and largest distance from the checked path.

Run: ``/work/venv/bin/python benchmarks/timing_bench.py`` (writes benchmarks/results/timing.json).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from vkc_up.timing import BaseLimitSettings, LimitDefaults, RuckigOptions, build_limits, parameterize
from vkc_up.timing.limits import LimitArrays
from vkc_up.timing.path import GeometricPath
from vkc_up.timing.ruckig_backend import reference_acceleration_scales
from vkc_up.timing.toppra_backend import ToppraAttempt, ToppraOptions, solve_toppra, trajectory_from_solution

NAMES = [
    "base_x", "base_y", "base_yaw",
    "shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3",
    "door_joint",
]
URDF = {  # UR5e-like velocities; the object joint carries its own
    "shoulder_pan": {"lower": -6.28, "upper": 6.28, "velocity": 3.14},
    "shoulder_lift": {"lower": -6.28, "upper": 6.28, "velocity": 3.14},
    "elbow": {"lower": -3.14, "upper": 3.14, "velocity": 3.14},
    "wrist_1": {"lower": -6.28, "upper": 6.28, "velocity": 6.28},
    "wrist_2": {"lower": -6.28, "upper": 6.28, "velocity": 6.28},
    "wrist_3": {"lower": -6.28, "upper": 6.28, "velocity": 6.28},
    "door_joint": {"lower": -3.14, "upper": 3.14, "velocity": 1.0},
}


def make_limits():
    return build_limits(
        NAMES, URDF, base_joints=NAMES[:3], base=BaseLimitSettings(),
        objects={"door_joint": {"acceleration": 1.0, "jerk": 10.0}},
        defaults=LimitDefaults(acceleration=4.0, jerk=40.0),
    )


def make_path(seed: int = 0, n: int = 100) -> np.ndarray:
    """A smooth random 10-DoF path through n waypoints (three sine harmonics per joint)."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)
    q = np.zeros((n, len(NAMES)))
    for k in range(1, 4):
        q += rng.normal(size=len(NAMES)) * np.sin(np.pi * k * s[:, None] + rng.uniform(0, 6, len(NAMES))) / k
    return q


def online_generator(traj, limits, rate_hz):
    """Ruckig as an online generator: each cycle, target = the next TOPPRA sample (for comparison).

    ``traj`` is a TOPPRA trajectory timed with the Ruckig backend's reduced reference limits, so every
    target is a state Ruckig accepts.
    """
    from ruckig import InputParameter, OutputParameter, Result, Ruckig

    lim = LimitArrays.of(NAMES, limits)
    n = len(traj.t) - 1
    dof = len(NAMES)
    otg = Ruckig(dof, 1.0 / rate_hz)
    inp, out = InputParameter(dof), OutputParameter(dof)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = lim.velocity, lim.acceleration, lim.jerk
    inp.current_position = traj.q[0]
    inp.current_velocity = np.zeros(dof)
    inp.current_acceleration = np.zeros(dof)
    qs = [traj.q[0]]
    k = 0
    t0 = time.perf_counter()
    while k < 50 * n:
        i = min(k + 1, n)
        inp.target_position = traj.q[i]
        inp.target_velocity = traj.qd[i] if i < n else np.zeros(dof)
        inp.target_acceleration = traj.qdd[i] if i < n else np.zeros(dof)
        res = otg.update(inp, out)
        qs.append(np.array(out.new_position))
        out.pass_to_input(inp)
        k += 1
        if i == n and res == Result.Finished:
            break
    return time.perf_counter() - t0, k / rate_hz, np.array(qs)


def median_ms(xs):
    return 1e3 * statistics.median(xs)


def measure(q, limits, lim, repeats: int) -> dict:
    """Wall and CPU times of TOPPRA alone and of both ``parameterize`` methods over ``repeats`` runs."""
    opts = ToppraOptions()

    def toppra_solve():
        g = GeometricPath(q, NAMES, spline_tolerance=0.005)
        sol = solve_toppra(g, lim, ToppraAttempt(), opts, opts.velocity_scale, opts.acceleration_scale)
        return trajectory_from_solution(sol, NAMES, 100.0)

    toppra_solve()  # warm-up (imports)
    parameterize(q, NAMES, limits, method="ruckig")
    load_before = os.getloadavg()
    runs = {k: [] for k in ("solve_s", "solve_cpu_s", "total_s", "ruckig_s", "ruckig_cpu_s", "ruckig_total_s")}
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        toppra_solve()
        runs["solve_s"].append(time.perf_counter() - t0)
        runs["solve_cpu_s"].append(time.process_time() - c0)
        t0 = time.perf_counter()
        traj_t = parameterize(q, NAMES, limits, method="toppra")
        runs["total_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        traj_r = parameterize(q, NAMES, limits, method="ruckig")
        runs["ruckig_total_s"].append(time.perf_counter() - t0)
        runs["ruckig_s"].append(traj_r.info["ruckig_s"])
        runs["ruckig_cpu_s"].append(traj_r.info["ruckig_cpu_s"])
    runs["traj_t"], runs["traj_r"], runs["load_before"] = traj_t, traj_r, load_before
    return runs


def compare_strategies(q, gp, limits, lim) -> list[dict]:
    """The online generator and knot-to-knot following at several strides, on the same path."""
    strategies = []
    ro = RuckigOptions()
    a_scale = reference_acceleration_scales(lim, ro.velocity_scale, ro.acceleration_scale, ro.stop_margin)
    ref_sol = solve_toppra(gp, lim, ToppraAttempt(), ToppraOptions(), ro.velocity_scale, a_scale)
    ref_traj = trajectory_from_solution(ref_sol, NAMES, 100.0)
    on_s, on_T, on_q = online_generator(ref_traj, limits, 100.0)
    strategies.append({
        "strategy": "online generator, target = next TOPPRA sample",
        "ruckig_ms": 1e3 * on_s, "duration_s": on_T,
        "max_path_deviation": float(gp.distance_to_polyline(on_q, 0.001).max()),
    })
    for stride in (1, 3, 5, 10):
        tr = parameterize(q, NAMES, limits, method="ruckig", ruckig_options=RuckigOptions(knot_stride=stride))
        strategies.append({
            "strategy": f"knot to knot on the smoothed TOPPRA reference, stride {stride}",
            "ruckig_ms": 1e3 * tr.info["ruckig_s"], "duration_s": tr.duration,
            "segments": tr.info["segments"],
            "max_path_deviation": tr.report.max_path_deviation,
            "max_jerk_ratio": tr.report.max_ratio["jerk"],
        })
    return strategies


def results_doc(q, repeats: int, runs: dict, strategies: list[dict]) -> dict:
    traj_t, traj_r = runs["traj_t"], runs["traj_r"]
    return {
        "path": {"waypoints": len(q), "dof": len(NAMES), "rate_hz": 100.0, "seed": 0},
        "repeats": repeats,
        "toppra_solve_ms_median": median_ms(runs["solve_s"]),
        "toppra_solve_ms_min": 1e3 * min(runs["solve_s"]),
        "toppra_solve_cpu_ms_median": median_ms(runs["solve_cpu_s"]),
        "toppra_parameterize_ms_median": median_ms(runs["total_s"]),
        "ruckig_ms_median": median_ms(runs["ruckig_s"]),
        "ruckig_ms_min": 1e3 * min(runs["ruckig_s"]),
        "ruckig_cpu_ms_median": median_ms(runs["ruckig_cpu_s"]),
        "ruckig_parameterize_ms_median": median_ms(runs["ruckig_total_s"]),
        "targets_ms": {"toppra": 50.0, "ruckig": 50.0},
        "toppra_duration_s": traj_t.duration,
        "ruckig_duration_s": traj_r.duration,
        "toppra_report": traj_t.report.to_dict(),
        "ruckig_report": traj_r.report.to_dict(),
        "ruckig_breakdown_ms": {k: 1e3 * traj_r.info[k] for k in
                                ("reference_s", "ruckig_s", "evaluator_s", "verify_s")},
        "ruckig_strategies": strategies,
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "load_average_before": runs["load_before"], "load_average_after": os.getloadavg()},
    }


def print_summary(results: dict, out: Path) -> None:
    print(f"TOPPRA solve (100 wp, 10 DoF):     median {results['toppra_solve_ms_median']:7.1f} ms wall,"
          f" {results['toppra_solve_cpu_ms_median']:.1f} ms CPU, min {results['toppra_solve_ms_min']:.1f} ms"
          "  (target ≤ 50)")
    print(f"TOPPRA parameterize + verify:      median {results['toppra_parameterize_ms_median']:7.1f} ms")
    print(f"Ruckig at 100 Hz over trajectory:  median {results['ruckig_ms_median']:7.1f} ms wall,"
          f" {results['ruckig_cpu_ms_median']:.1f} ms CPU, min {results['ruckig_ms_min']:.1f} ms"
          "  (target ≤ 50)")
    print(f"Ruckig parameterize + verify:      median {results['ruckig_parameterize_ms_median']:7.1f} ms")
    print(f"durations: TOPPRA {results['toppra_duration_s']:.2f} s, Ruckig {results['ruckig_duration_s']:.2f} s")
    for s in results["ruckig_strategies"]:
        print(f"  {s['strategy']:<62} {s['ruckig_ms']:7.1f} ms  T {s['duration_s']:6.2f} s"
              f"  path dev {s['max_path_deviation']:.4f}")
    print(f"load average {results['machine']['load_average_before']} -> {os.getloadavg()}; wrote {out}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "timing.json"))
    args = ap.parse_args()

    limits = make_limits()
    q = make_path()
    lim = LimitArrays.of(NAMES, limits)
    gp = GeometricPath(q, NAMES, spline_tolerance=0.005)
    runs = measure(q, limits, lim, args.repeats)
    results = results_doc(q, args.repeats, runs, compare_strategies(q, gp, limits, lim))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(results, indent=2))
    os.replace(tmp, out)
    print_summary(results, out)


if __name__ == "__main__":
    main()
