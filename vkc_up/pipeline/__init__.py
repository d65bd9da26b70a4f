"""The whole pipeline on one task: task plan -> motion per action -> timing -> replay -> outputs.

:func:`run_task` composes the areas of the library::

    task spec ──► vkc_up.tasks.plan_text (PDDL text, Fast Downward / LAPKT, independently checked plan)
              ──► motion: the motion layer's plan execution on a MotionSession (planning world; one
                  registered handler per action, tool use included; RRT-Connect or trajopt back-end;
                  retries with a growing budget; a failing action re-plans the pick before it)
              ──► timing: vkc_up.timing.parameterize (TOPPRA or Ruckig) + verification of each path
              ──► replay: each timed segment driven through a second, independent world (the
                  *execution* world: it starts from the task spec and only ever sees the timed
                  trajectories and the picks / places they end in), collision report per action,
                  frames rendered with PyBullet's TinyRenderer
              ──► outputs: plan.json, trajectory.json / .csv, summary.json, demo.gif

The modules, in the order of a run:

- :mod:`~vkc_up.pipeline.options`: :class:`PipelineOptions` and its stage groups;
- :mod:`~vkc_up.pipeline.preparation`: :func:`prepare`, every check that can fail before the long
  work starts (bad task, model, option or folder; no plan), raising and writing nothing;
- :mod:`~vkc_up.pipeline.motion`: :func:`plan_motions`, motion per action with retries and pick
  backtracking;
- :mod:`~vkc_up.pipeline.execution`: :func:`execute`, timing, replay and sync in the execution world;
- :mod:`~vkc_up.pipeline.outputs`: the files;
- :mod:`~vkc_up.pipeline.records`: :class:`ActionRecord` and :class:`TaskRun`, what a run reports.

Example::

    import vkc_up
    run = vkc_up.run_task("drawer", out="out/drawer", seed=0)
    run.success, [a.status for a in run.actions], run.outputs["animation"]
"""

from vkc_up.pipeline.execution import SYNC_TOLERANCE, execute, state_error, sync_error
from vkc_up.pipeline.motion import (
    make_action_runner,
    plan_motions,
    world_options,
)
from vkc_up.pipeline.options import (
    FLAT_OPTIONS,
    MotionStage,
    PipelineOptions,
    RecordStage,
    RenderStage,
    ReplayStage,
    TimingStage,
)
from vkc_up.pipeline.outputs import OUTPUT_FILES, write_outputs, write_summary
from vkc_up.pipeline.preparation import Prepared, check_models, check_output_dir, prepare, resolve_task
from vkc_up.pipeline.records import ActionRecord, TaskRun
from vkc_up.pipeline.run import run_task

__all__ = [
    "FLAT_OPTIONS",
    "OUTPUT_FILES",
    "SYNC_TOLERANCE",
    "ActionRecord",
    "MotionStage",
    "PipelineOptions",
    "Prepared",
    "RecordStage",
    "RenderStage",
    "ReplayStage",
    "TaskRun",
    "TimingStage",
    "check_models",
    "check_output_dir",
    "execute",
    "make_action_runner",
    "plan_motions",
    "prepare",
    "resolve_task",
    "run_task",
    "state_error",
    "sync_error",
    "world_options",
    "write_outputs",
    "write_summary",
]
