"""The files a run writes: ``plan.json``, ``trajectory.json`` / ``.csv``, the animation, ``summary.json``.

A run writes its files into its staging folder (:class:`~vkc_up.pipeline.run_folder.RunFolder`),
which moves them into the output folder when the run is complete, ``summary.json`` last; the paths
recorded in ``run.outputs`` (and so in ``summary.json``) are where the files are once moved. Any file a
run writes into the staging folder is moved with the others: a new output needs no list updated.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vkc_up.atomic_io import write_text_atomic

if TYPE_CHECKING:
    from vkc_up.pipeline.preparation import Prepared
    from vkc_up.pipeline.records import TaskRun
    from vkc_up.viz.recording import Recording
    from vkc_up.viz.scene_view import TaskFilm

#: The files of every run with an output folder (the animation and the recording are added when made).
OUTPUT_FILES = ("plan.json", "trajectory.json", "trajectory.csv", "summary.json")

if TYPE_CHECKING:
    from vkc_up.pipeline.run_folder import RunFolder


def _write_json(path: Path, obj: Any) -> Path:
    """Write JSON atomically (temporary file in the same folder, then rename)."""
    return write_text_atomic(path, json.dumps(obj, indent=2, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_outputs(run: TaskRun, prep: Prepared, folder: RunFolder, film: TaskFilm | None = None,
                  recording: Recording | None = None) -> None:
    """plan.json, trajectory.json / .csv (if any segment), the animation (if ``film`` has frames), the
    recording ``vkc-up view`` plays (if any) into ``folder``'s staging folder; fills ``run.outputs``
    (final paths) and ``run.run_id``. ``summary.json`` is written last, by :func:`write_summary`."""
    from vkc_up.timing import write_trajectory

    out, o = folder.stage, prep.options
    run.run_id = folder.run_id
    plan = prep.plan.to_dict() | {"task": prep.task.name, "encoding": o.encoding}
    run.outputs["plan"] = str(folder.final(_write_json(out / "plan.json", plan)))
    if run.segments:
        meta = {"task": prep.task.name, "encoding": o.encoding, "motion": o.motion.backend,
                "timing": o.timing.method, "seed": o.seed, "success": run.success, "run_id": folder.run_id}
        pj, pc = write_trajectory(out, _with_mimic_joints(run.segments, prep.robot or _task_robot(prep)),
                                  metadata=meta)
        run.outputs["trajectory_json"], run.outputs["trajectory_csv"] = str(folder.final(pj)), str(folder.final(pc))
    if film is not None and film.frames:
        path = film.write(out / o.render.animation, fps=o.render.fps)
        run.outputs["animation"] = str(folder.final(path))
    if recording is not None:
        t0 = time.perf_counter()
        run.outputs["recording"] = str(folder.final(recording.write(out / o.record.recording)))
        run.times["record"] = run.times.get("record", 0.0) + time.perf_counter() - t0
    run.outputs["summary"] = str(folder.final("summary.json"))


def _task_robot(prep: Prepared):
    """The task's robot, for a :class:`Prepared` made without one."""
    from vkc_up.robots import task_robot

    return task_robot(prep.task.robot.model, prep.task.robot.params)


def _with_mimic_joints(segments, robot):
    """The segments with the mimic joints of ``robot`` (the run's
    :class:`~vkc_up.robots.RobotDescription`) as columns beside their drivers."""
    from dataclasses import replace

    from vkc_up.timing.export import with_followers

    tree = robot.planning_tree()
    followers = {n: (m.joint, m.multiplier, m.offset) for n in tree.mimic_joint_names
                 for m in (tree.joints[n].mimic,)}
    if not followers:
        return segments
    return [replace(seg, trajectory=with_followers(seg.trajectory, followers)) for seg in segments]


def write_summary(run: TaskRun, folder: RunFolder) -> Path:
    """Write ``summary.json`` (:meth:`~vkc_up.pipeline.records.TaskRun.to_dict`) into ``folder``'s
    staging folder; it is moved into place last."""
    return _write_json(folder.stage / "summary.json", run.to_dict())
