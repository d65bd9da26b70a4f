"""Run a task with another robot: :func:`with_robot` swaps the robot of a task spec.

A task's grasps are attach-link -> end-effector transforms written for the task robot's hand. Each is
carried through the tool frames (the old hand's TCP pose in the attach link, re-expressed for the new
hand, :meth:`~vkc_up.robots.ToolFrame.ee_grasp`), so the new TCP lands where the old one did with the
same approach and closing directions. The start arm posture and the named configurations name the
old robot's joints: left at the old robot's home they become the new robot's home; any other posture
of joints the new robot lacks is an error (there is no meaningful translation of joint values).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import replace

from vkc_up.errors import TaskSpecError

#: How far (rad / m) a start value may differ from the old robot's home and still count as "home".
HOME_TOLERANCE = 1e-6


def with_robot(task, robot: str | os.PathLike):
    """``task`` with its robot replaced by ``robot`` (a shipped name or a robot file path).

    Raises:
        RobotError: ``robot`` (or the task's own robot) is not a valid robot.
        TaskSpecError: the task's start posture or a configuration names joints of the old robot
            with values other than its home.
    """
    from vkc_up.robots import task_robot

    old = task_robot(task.robot.model, task.robot.params)
    new = task_robot(str(robot))
    if new.source == old.source:
        return task
    label = f"task {task.name!r} with robot {new.name!r}"
    objects = tuple(replace(o, grasp=_carried(o.grasp, old, new)) if o.grasp is not None else o
                    for o in task.objects)
    configs = {}
    for k, c in task.robot.configs.items():
        arm = _posture(c.arm, old, new, f"{label}: robot.configs.{k}.arm")
        configs[k] = replace(c, arm=dict(new.home) if arm is None else arm)
    start = _posture(task.robot.arm, old, new, f"{label}: robot.arm")
    spec = replace(task.robot, model=str(robot), params={}, arm={} if start is None else start, configs=configs)
    return replace(task, objects=objects, robot=spec)


def _carried(grasp, old, new):
    """The grasp for ``new``'s hand that puts its TCP where ``old``'s TCP was."""
    from vkc_up.kinematics import se3
    from vkc_up.scene import Pose

    G = se3.pose_to_matrix(grasp.pose.xyz, grasp.pose.quat)
    xyz, quat = se3.matrix_to_pose(new.tool.ee_grasp(old.tool.tool_pose(G)))
    return replace(grasp, pose=Pose(tuple(map(float, xyz)), tuple(map(float, quat))))


def _posture(arm: Mapping[str, float], old, new, where: str) -> dict[str, float] | None:
    """A posture for ``new``: kept if it names only ``new``'s group joints; None (stands for the new
    robot's home) if it is ``old``'s home or a part of it."""
    if all(n in new.group for n in arm):
        return dict(arm)
    if all(n in old.home and abs(v - old.home[n]) <= HOME_TOLERANCE for n, v in arm.items()):
        return None
    foreign = sorted(n for n in arm if n not in new.group)
    raise TaskSpecError(f"{where} sets joint(s) {', '.join(foreign[:4])} away from robot {old.name!r}'s home; "
                        f"robot {new.name!r} has no such joint (its group: {', '.join(new.group)})")
