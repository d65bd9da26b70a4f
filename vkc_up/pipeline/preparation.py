"""Everything a user can get wrong, checked before the long work starts, and the task plan.

:func:`prepare` checks the task (name or YAML file; model files that do not exist), the options, the
output folder (must be writable), the plan (a goal the scene cannot satisfy is a
:class:`~vkc_up.errors.PlanningError`) and the motion scene (every model loads). A failure raises a
:class:`~vkc_up.errors.VkcError` subclass and writes nothing, so a bad input costs seconds, not the
minutes of motion planning that would otherwise precede it.
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from vkc_up.errors import MotionError, PlanningError, VkcError
from vkc_up.pipeline.motion import world_options
from vkc_up.pipeline.options import PipelineOptions

if TYPE_CHECKING:
    from vkc_up.motion.session import MotionSession
    from vkc_up.planners.result import PlanResult
    from vkc_up.robots import RobotDescription
    from vkc_up.scene import TaskSpec


def resolve_task(task, objects: int | None = None, seed: int = 0, robot: str | os.PathLike | None = None):
    """A :class:`~vkc_up.scene.TaskSpec` from a spec, a generator name or a YAML path; a generated
    task is laid out for ``robot`` (its tables and base poses, :func:`vkc_up.scene.generators.get_task`).

    Raises:
        TaskSpecError: unknown name, bad file, or a model file that does not exist.
    """
    return _resolved(task, objects, seed, robot)[0]


def _resolved(task, objects: int | None, seed: int, robot: str | os.PathLike | None):
    """:func:`resolve_task` and the task's robot description it checked."""
    from vkc_up.scene.generators import get_task
    from vkc_up.scene import TaskSpec

    spec = task if isinstance(task, TaskSpec) else get_task(task, objects=objects, seed=seed,
                                                            robot=None if robot is None else str(robot))
    return spec, check_models(spec)


def check_models(task) -> RobotDescription:
    """The task against its models: files exist and load, generator parameters are valid, grasp links
    and joints exist (:func:`vkc_up.scene.model_checks.check_models`); returns the task's robot.

    Raises:
        TaskSpecError: naming the object / obstacle and what is wrong.
    """
    from vkc_up.scene.model_checks import check_models as check_against_models

    return check_against_models(task)


def check_output_dir(out: str | os.PathLike, create: bool = False) -> Path:
    """Check that ``out`` can be created (if missing) and written; create it only if ``create``.

    Raises:
        VkcError: ``out`` is a file, or it (or its nearest existing parent folder) is not writable.
    """
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise VkcError(f"output folder {p} is a file, not a folder")
    probe_dir = p
    while not probe_dir.exists():
        if probe_dir.parent == probe_dir:
            break
        probe_dir = probe_dir.parent
    if probe_dir.exists() and not probe_dir.is_dir():
        raise VkcError(f"output folder {p} cannot be created: {probe_dir} is a file")
    try:
        fd, probe = tempfile.mkstemp(prefix=".vkc_up_probe_", dir=probe_dir)
        os.close(fd)
        os.unlink(probe)
        if create:
            p.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise VkcError(f"output folder {p} cannot be written: {err.strerror or err}") from None
    return p


@dataclass
class Prepared:
    """A task checked and planned, ready for :func:`~vkc_up.pipeline.execute` (see :func:`prepare`).

    ``session`` is the planning world built by the check that every model loads; ``execute`` takes
    it over (and closes it), so a :class:`Prepared` runs once. ``robot`` is the task's robot
    description, resolved once by the checks: the run's worlds and outputs all take this one
    (None: each resolves the task's own).
    """

    task: TaskSpec
    options: PipelineOptions
    plan: PlanResult
    out: Path | None
    plan_time_s: float
    session: MotionSession | None = None
    robot: RobotDescription | None = None


def prepare(task, options: PipelineOptions | None = None, out: str | os.PathLike | None = None, *,
            objects: int | None = None, task_seed: int = 0, robot: str | os.PathLike | None = None) -> Prepared:
    """Check everything and plan: the quick part of :func:`~vkc_up.pipeline.run_task`, which raises on bad input.

    ``robot`` (a shipped name or a robot file path) replaces the task's robot
    (:func:`~vkc_up.pipeline.robot_swap.with_robot`: grasps carried over through the tool frames).

    Raises:
        TaskSpecError / MotionError / TimingError / VkcError: bad task, model, option or folder.
        PlanningError: the planner finds no plan (the goal cannot be reached in this scene).
    """
    from vkc_up.planners.names import DEFAULT_PLANNER
    from vkc_up.tasks import needs_up, plan, plan_text

    opts = options or PipelineOptions()
    opts.check()
    spec, description = _resolved(task, objects, task_seed, robot)
    if robot is not None:
        from vkc_up.pipeline.robot_swap import with_robot

        swapped = with_robot(spec, robot)
        if swapped is not spec:  # another robot: the planning world resolves it
            spec, description = swapped, None
    out_dir = check_output_dir(out) if out is not None else None  # checked, created after planning
    t0 = time.perf_counter()
    planner = opts.planner or DEFAULT_PLANNER
    # the PDDL route unless the planner string needs a UP problem: no unified-planning start-up
    route = plan if needs_up(planner) else plan_text
    res = route(spec, encoding=opts.encoding, planner=planner, timeout_s=opts.plan_timeout_s)
    if not res.solved:
        why = f": {res.message}" if res.message else ""
        raise PlanningError(f"task {spec.name!r} ({opts.encoding} encoding): no plan reaches the goal "
                            f"({res.status}{why})")
    plan_time = time.perf_counter() - t0
    from vkc_up.motion.session import MotionSession

    try:  # every model loads (a malformed URDF is found here, not after minutes of planning)
        session = MotionSession(spec, world_options=world_options(opts), robot=description)
    except (VkcError, OSError) as err:
        raise MotionError(f"task {spec.name!r}: the scene cannot be built: {err}") from None
    if out_dir is not None:
        try:
            check_output_dir(out_dir, create=True)
        except VkcError:
            session.close()
            raise
    return Prepared(spec, opts, res, out_dir, plan_time, session, session.robot)

