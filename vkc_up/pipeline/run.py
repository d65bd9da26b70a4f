""":func:`run_task`: check and plan a task (:func:`~vkc_up.pipeline.prepare`), then execute it."""

from __future__ import annotations

import os
from typing import Any

from vkc_up.pipeline.execution import execute
from vkc_up.pipeline.options import MotionStage, PipelineOptions, TimingStage
from vkc_up.pipeline.preparation import prepare
from vkc_up.pipeline.records import TaskRun


def run_task(task, encoding: str = "vkc", motion: str | MotionStage = "rrt",
             timing: str | TimingStage = "toppra", seed: int = 0, out: str | os.PathLike | None = None, *,
             objects: int | None = None, options: PipelineOptions | None = None,
             robot: str | os.PathLike | None = None, **overrides: Any) -> TaskRun:
    """Plan a task and execute it: motion per action, timing, replay, outputs.

    Args:
        task: a :class:`~vkc_up.scene.TaskSpec`, a generator name (``arena``, ``drawer``, ``door``,
            ``rearrange``) or a YAML path.
        encoding: ``vkc`` or ``conventional``.
        motion: the motion back-end, ``rrt`` or ``trajopt`` (or a whole
            :class:`~vkc_up.pipeline.options.MotionStage`).
        timing: the timing method, ``toppra`` or ``ruckig`` (or a whole
            :class:`~vkc_up.pipeline.options.TimingStage`).
        seed: random seed of the motion layer (and of the ``rearrange`` generator).
        out: output folder (None: nothing is written, the result is returned only).
        objects: number of objects (``rearrange``).
        robot: run the task with this robot instead of its own (a shipped name or a robot file;
            :func:`~vkc_up.pipeline.robot_swap.with_robot`).
        options: full :class:`~vkc_up.pipeline.options.PipelineOptions` (its encoding, motion
            back-end, timing method and seed are replaced by the arguments above).
        **overrides: any other option, by its field name in :class:`PipelineOptions` or its flat
            name in a group (``evaluations=30_000``, ``render=False``, ``width=96``; see
            :data:`~vkc_up.pipeline.options.FLAT_OPTIONS`).

    Returns:
        The :class:`~vkc_up.pipeline.records.TaskRun`; ``success`` is False if an action failed
        (see its records).

    Raises:
        VkcError: bad input (an unknown option among them), found before any motion planning
            (nothing is written then).
        PlanningError: no task plan.

    Example::

        run = run_task("drawer", out="out/drawer", seed=0)
        run.success, [a.status for a in run.actions], run.outputs["animation"]
    """
    opts = (options or PipelineOptions()).with_overrides(encoding=encoding, motion=motion, timing=timing,
                                                         seed=seed, **overrides)
    prep = prepare(task, opts, out, objects=objects, task_seed=seed, robot=robot)
    return execute(prep)
