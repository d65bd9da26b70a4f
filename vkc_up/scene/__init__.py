"""Task and scene specifications: objects, symbolic states and their geometry, robot start, goal.

See :mod:`vkc_up.scene.spec` for the layout of a spec, its YAML form and its validation;
:mod:`vkc_up.scene.model_checks` checks a spec against the models it names (generator parameters,
grasp links, joints), which needs the models built; :mod:`vkc_up.scene.generators` builds the
built-in tasks (``get_task``, ``rearrange``, ``drawer``, ``door``, ``arena``).
"""

from vkc_up.scene.spec import (
    BasePose,
    Grasp,
    JointState,
    ObjectSpec,
    Obstacle,
    Place,
    Pose,
    RobotConfig,
    RobotSpec,
    TaskSpec,
    dump_task,
    load_task,
    task_to_yaml,
    yaw_quat,
)

__all__ = [
    "BasePose",
    "Grasp",
    "JointState",
    "ObjectSpec",
    "Obstacle",
    "Place",
    "Pose",
    "RobotConfig",
    "RobotSpec",
    "TaskSpec",
    "dump_task",
    "load_task",
    "task_to_yaml",
    "yaw_quat",
]
