"""The run viewer's two candidates on the arena run: viser (chosen) and Rerun.

One arena demo run (``run_task("arena")``, seed 0, with an output folder) writes the recording that
``vkc-up view`` plays; its ``times_s["record"]`` is what recording adds to the demo (sampling the
execution world along every trajectory, then writing ``recording.npz``). The same recording is then
written again, ``--repeats`` times, in each candidate's form:

- viser: our ``recording.npz`` (:meth:`vkc_up.viz.recording.Recording.write`), which
  ``vkc-up view`` serves through viser;
- Rerun: an ``.rrd`` file with the same content in Rerun's own types (every shape as a static
  box / ellipsoid / mesh, its poses as one ``Transform3D`` column on a ``t`` timeline, the robot's
  joint positions and velocities as scalar columns, the actions as text log lines, the markers as
  points, the base path as a line strip), skipped when ``rerun-sdk`` is not installed.

Install size is the bytes on disk of each package and of the dependencies vkc_up does not already
have (from the installed distributions' RECORD files); import time is ``import viser`` /
``import rerun`` in a fresh interpreter (our ``recording.npz`` needs neither: only NumPy writes it). The machine's load average is recorded.
Writes ``results/viewer_compare.json`` and prints a Markdown table.

Usage: ``python benchmarks/viewer_compare.py [--repeats 5] [--out benchmarks/results]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from importlib import metadata
from pathlib import Path

import numpy as np

#: Packages each candidate brings that vkc_up's own dependencies do not.
EXTRA_PACKAGES = {"viser": ["viser", "msgspec", "websockets", "zstandard"], "rerun": ["rerun-sdk", "pyarrow"]}


def installed_mb(names: list[str]) -> float | None:
    """Megabytes on disk of the installed distributions ``names`` (None if one is missing)."""
    total = 0
    for n in names:
        try:
            files = metadata.distribution(n).files or []
        except metadata.PackageNotFoundError:
            return None
        total += sum(f.size or 0 for f in files)
    return total / 1e6


def write_rrd(rec, path: Path) -> None:
    """The recording in Rerun's types, saved to ``path`` (see the module docstring)."""
    import rerun as rr

    from vkc_up.viz.viewer import shape_mesh

    stream = rr.RecordingStream("vkc_up_run")
    stream.save(str(path))
    for k, node in enumerate(rec.nodes):
        entity = f"world/{node.owner}/{k}"
        color = [int(255 * c) for c in node.rgba]
        if node.shape == "box":
            geom = rr.Boxes3D(half_sizes=[[s / 2 for s in node.size]], colors=[color], fill_mode="solid")
        elif node.shape == "sphere":
            geom = rr.Ellipsoids3D(half_sizes=[[node.size[0]] * 3], colors=[color], fill_mode="solid")
        else:
            mesh = shape_mesh(rec, node)
            if mesh is None:
                continue
            geom = rr.Mesh3D(vertex_positions=mesh.vertices, triangle_indices=mesh.faces, albedo_factor=color)
        stream.log(entity, geom, static=True)
        ok = np.isfinite(rec.poses[:, k, 0])
        p = rec.poses[ok, k].astype(float)
        stream.send_columns(entity, indexes=[rr.TimeColumn("t", duration=rec.t[ok])],
                            columns=rr.Transform3D.columns(translation=p[:, :3], quaternion=p[:, 3:]))
    t = rr.TimeColumn("t", duration=rec.t)
    for j, name in enumerate(rec.joint_names):
        stream.send_columns(f"joints/q/{name}", indexes=[t], columns=rr.Scalars.columns(scalars=rec.q[:, j]))
        stream.send_columns(f"joints/qd/{name}", indexes=[t], columns=rr.Scalars.columns(scalars=rec.qd[:, j]))
    for a in rec.actions:
        stream.set_time("t", duration=a.t0)
        stream.log("actions", rr.TextLog(f"{a.index}: {a.action} [{a.status}] {a.reason}"))
    for m in rec.markers:
        stream.set_time("t", duration=m.t)
        stream.log("markers", rr.Points3D([m.position], labels=[m.text], radii=[0.06]))
    xy = np.column_stack([rec.q[:, :2], np.full(len(rec.t), 0.01)])
    stream.log("world/base_path", rr.LineStrips3D([xy]), static=True)
    stream.flush()
    stream.disconnect()


def import_s(module: str) -> float | None:
    """Wall seconds of ``import module`` in a fresh interpreter (None if it is not installed)."""
    import subprocess
    import sys

    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    return float(proc.stdout.split()[-1]) if proc.returncode == 0 else None


def timed(fn, repeats: int) -> float:
    """Median wall seconds of ``fn()`` over ``repeats`` calls."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def measure(repeats: int) -> dict:
    from vkc_up.pipeline import run_task
    from vkc_up.viz.recording import read_recording

    load = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory(prefix="vkc_view_bench_") as tmp:
        tmp = Path(tmp)
        run = run_task("arena", seed=0, out=tmp / "arena")
        rec = read_recording(run.outputs["recording"])
        out = {"run": {"success": run.success, "demo_total_s": run.times["total"],
                       "record_s": run.times["record"], "render_s": run.times["render"],
                       "trajectory_s": run.trajectory_duration_s, "samples": len(rec.t), "nodes": len(rec.nodes)}}
        npz = tmp / "again.npz"
        out["viser"] = {"write_s": timed(lambda: rec.write(npz), repeats), "file_mb": npz.stat().st_size / 1e6,
                        "install_mb": installed_mb(EXTRA_PACKAGES["viser"]), "import_s": import_s("viser")}
        out["rerun"] = {"install_mb": installed_mb(EXTRA_PACKAGES["rerun"]), "import_s": import_s("rerun")}
        if out["rerun"]["install_mb"] is not None:
            rrd = tmp / "again.rrd"
            out["rerun"].update(write_s=timed(lambda: write_rrd(rec, rrd), repeats), file_mb=rrd.stat().st_size / 1e6)
    load.append(os.getloadavg()[0])
    out["load_avg_1min"] = load
    return out


def table(res: dict) -> str:
    r = res["run"]

    def f(v, fmt):
        return "–" if v is None else format(v, fmt)

    rows = ["| candidate | install (extra packages) | import | recording file | write it (median) |",
            "|---|---|---|---|---|"]
    for name in ("viser", "rerun"):
        c = res[name]
        rows.append(f"| {name} | {f(c.get('install_mb'), '.0f')} MB | {f(c.get('import_s'), '.2f')} s | "
                    f"{f(c.get('file_mb'), '.2f')} MB | {f(c.get('write_s'), '.3f')} s |")
    rows.append("")
    rows.append(f"Arena run: {r['samples']} samples × {r['nodes']} shapes over {r['trajectory_s']:.1f} s of motion; "
                f"recording added {r['record_s']:.2f} s to a {r['demo_total_s']:.1f} s demo (GIF "
                f"{r['render_s']:.1f} s); load average {res['load_avg_1min'][0]:.1f} → {res['load_avg_1min'][1]:.1f}.")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = ap.parse_args()
    res = measure(args.repeats)
    Path(args.out, "viewer_compare.json").write_text(json.dumps(res, indent=2) + "\n")
    print(table(res))


if __name__ == "__main__":
    main()
