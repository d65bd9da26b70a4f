"""Checks of a task spec against the models it names, made before anything is planned or written.

:meth:`TaskSpec.validate <vkc_up.scene.spec.TaskSpec.validate>` checks the spec on its own; the checks
here need the models themselves: every model is a known generator or an existing, readable URDF; every
generator parameter is one the generator takes, with a sensible value (a cube of size NaN or -0.2
builds, and motion planning on it then "succeeds" meaninglessly); every grasp link and articulation
joint exists in the object's model, so a typo is a one-line error at once rather than a failed action
after outputs were written.
"""

from __future__ import annotations

import inspect
import math
from pathlib import Path
from typing import Any, Callable, Mapping

from vkc_up.errors import RobotError, TaskSpecError, UrdfError, brief

#: the largest value a size, length or mass parameter of a model generator may take (m or kg).
MAX_MODEL_PARAMETER = 100.0
#: numeric generator parameters for which 0 is meaningful (``door(wall_length=0)``: no wall).
_MAY_BE_ZERO = frozenset({"wall_length"})


def check_generator_params(generator: Callable, params: Mapping[str, Any], where: str) -> None:
    """Every entry of ``params`` is a keyword parameter of ``generator`` (other than ``name``); a
    parameter whose default is a number takes a finite number in (0, :data:`MAX_MODEL_PARAMETER`]
    (0 allowed where it means "none"), one whose default is text takes a short string.

    Raises:
        TaskSpecError: naming ``where`` and the parameter.
    """
    signature = inspect.signature(generator).parameters
    known = sorted(n for n in signature if n != "name")
    for key, value in params.items():
        if key not in known:
            raise TaskSpecError(f"{where}: unknown model parameter {brief(key, 40)} (known: {', '.join(known)})")
        default = signature[key].default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise TaskSpecError(f"{where}.{key}: expected true or false, got {brief(value)}")
        elif isinstance(default, (int, float)):
            _check_size(value, f"{where}.{key}", key in _MAY_BE_ZERO)
        elif isinstance(default, str) and not (isinstance(value, str) and len(value) <= 40):
            raise TaskSpecError(f"{where}.{key}: expected a short string, got {brief(value)}")


def _check_size(value: Any, where: str, may_be_zero: bool) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TaskSpecError(f"{where}: expected a number, got {brief(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise TaskSpecError(f"{where}: number {brief(value)} is out of range") from None
    low_ok = number >= 0 if may_be_zero else number > 0
    if not (math.isfinite(number) and low_ok and number <= MAX_MODEL_PARAMETER):
        bound = ">= 0" if may_be_zero else "> 0"
        raise TaskSpecError(f"{where}: expected a finite number {bound} and <= {MAX_MODEL_PARAMETER:g}, "
                            f"got {brief(value)}")


def _model_tree(label: str, what: str, name: str, model: str, params: Mapping[str, Any]):
    """The kinematic tree of ``model`` as the motion side builds it
    (:func:`~vkc_up.kinematics.models.scene_tree`), or raise TaskSpecError naming the entry."""
    from vkc_up.kinematics.models import OBJECT_GENERATORS, scene_tree

    where = f"{label}: {what} {name!r}"
    if model in OBJECT_GENERATORS:
        check_generator_params(OBJECT_GENERATORS[model], params, f"{where}: params")
        try:
            return scene_tree(model, name, params)
        except (UrdfError, TypeError, ValueError) as err:
            raise TaskSpecError(f"{where}: model {model!r}: {brief(str(err), 160)[1:-1]}") from None
    if params:
        raise TaskSpecError(f"{where}: model {brief(model)} is a URDF file: generator parameters "
                            f"do not apply")
    if not Path(model).is_file():
        raise TaskSpecError(f"{where}: model file {brief(model, 200)[1:-1]} does not exist")
    try:
        return scene_tree(model, name)
    except UrdfError as err:
        raise TaskSpecError(f"{where}: {err}") from None


def check_models(task):
    """Check ``task`` against its models (see the module docstring); returns the task's robot
    (:class:`~vkc_up.robots.RobotDescription`), resolved here once for the run.

    Raises:
        TaskSpecError: naming the object, obstacle or robot and what is wrong.
    """
    from vkc_up.robots import task_robot

    label = f"task {brief(task.name)}"
    try:
        robot = task_robot(task.robot.model, task.robot.params)
    except RobotError as err:
        raise TaskSpecError(f"{label}: robot: {err}") from None
    for o in task.objects:
        if o.model is None:
            continue
        tree = _model_tree(label, "object", o.name, o.model, o.params)
        if o.grasp is not None and o.grasp.link not in tree.links:
            raise TaskSpecError(f"{label}: object {o.name!r}: grasp link {brief(o.grasp.link)} is not a link "
                                f"of its model {brief(o.model)}")
        if o.kind == "articulated" and o.joint not in tree.joints:
            raise TaskSpecError(f"{label}: object {o.name!r}: joint {brief(o.joint)} is not a joint of its "
                                f"model {brief(o.model)}")
        if o.kind == "articulated" and not tree.joints[o.joint].movable:
            raise TaskSpecError(f"{label}: object {o.name!r}: joint {brief(o.joint)} of its model is "
                                f"{tree.joints[o.joint].type}, not prismatic or revolute")
    for b in task.obstacles:
        if b.model is not None:
            _model_tree(label, "obstacle", b.name, b.model, b.params)
    return robot
