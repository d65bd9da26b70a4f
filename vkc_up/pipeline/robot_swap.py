"""Run a task with another robot: :func:`with_robot` swaps the robot of a task spec.

A task's grasps are attach-link -> end-effector transforms written for the task robot's hand. Each is
carried through the tool frames (the old hand's TCP pose in the attach link, re-expressed for the new
hand, :meth:`~vkc_up.robots.ToolFrame.ee_grasp`), so the new TCP lands where the old one did with the
same approach and closing directions; a grasp made through a tool (the arena's cube, held by the
stick's tip) belongs to the tool and is kept. The start arm posture and the named configurations name the
old robot's joints: left at the old robot's home they become the new robot's home; any other posture
of joints the new robot lacks is an error (there is no meaningful translation of joint values).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from vkc_up.errors import TaskSpecError

#: How far (rad / m) a start value may differ from the old robot's home and still count as "home".
HOME_TOLERANCE = 1e-6


def with_robot(task, robot: str | os.PathLike):
    """``task`` with its robot replaced by ``robot`` (a shipped name or a robot file path).

    Raises:
        RobotError: ``robot`` (or the task's own robot) is not a valid robot.
        TaskSpecError: the task's start posture or a configuration names joints of the old robot
            with values other than its home, or an object the task grasps is wider than the new
            robot's hand opens.
    """
    from vkc_up.robots import task_robot

    old = task_robot(task.robot.model, task.robot.params)
    new = task_robot(str(robot))
    if new.source == old.source:
        return task
    label = f"task {task.name!r} with robot {new.name!r}"
    tools_pick = _picked_through_tools(task)
    wide = _wider_than_hand(task, old, new, tools_pick)
    if wide:
        raise TaskSpecError(f"{label}: {wide}")
    objects = tuple(replace(o, grasp=_carried(o.grasp, old, new)) if o.grasp is not None and o.name not in tools_pick
                    else o for o in task.objects)
    configs = {}
    for k, c in task.robot.configs.items():
        arm = _posture(c.arm, old, new, f"{label}: robot.configs.{k}.arm")
        configs[k] = replace(c, arm=dict(new.home) if arm is None else arm)
    start = _posture(task.robot.arm, old, new, f"{label}: robot.arm")
    spec = replace(task.robot, model=str(robot), params={}, arm={} if start is None else start, configs=configs)
    return replace(task, objects=objects, robot=spec)


def _picked_through_tools(task) -> set[str]:
    """Objects a tool picks (those a tool-only place accepts): their grasp is the tool tip's, which
    no hand swap changes; a hand that picks them later takes its own grasp candidates
    (:mod:`vkc_up.motion.grasp_candidates`)."""
    rigid = [o.name for o in task.objects if o.kind == "rigid"]
    return {name for p in task.places if p.tool_only for name in (p.accepts or rigid)}


def _wider_than_hand(task, old, new, tools_pick: set[str]) -> str | None:
    """Why ``new``'s hand cannot hold one of the task's rigid objects or tools (one line), or None:
    the object's box, across the closing axis of the grasp carried over (for an object a tool picks,
    across its thinnest side), is wider than the hand opens. Robots without a described hand and
    objects from URDF files are not judged."""
    if new.hand is None:
        return None
    from vkc_up.kinematics import se3
    from vkc_up.kinematics.models import OBJECT_GENERATORS, object_model

    for o in task.objects:
        if o.grasp is None or o.kind == "articulated" or o.model not in OBJECT_GENERATORS:
            continue
        link = object_model(o.model, o.name, **o.params).tree.links.get(o.grasp.link)
        boxes = [c for c in (link.collisions if link is not None else []) if c.geometry.box is not None]
        if not boxes:
            continue
        pts = np.vstack([(np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
                          * np.asarray(c.geometry.box.size) / 2.0) @ c.origin[:3, :3].T + c.origin[:3, 3]
                         for c in boxes])
        size = pts.max(axis=0) - pts.min(axis=0)
        if o.name in tools_pick:
            across = float(size.min())
        else:
            # the canonical tool frame's closing axis (y) in the attach link: the same for both hands
            closing = old.tool.tool_pose(se3.pose_to_matrix(o.grasp.pose.xyz, o.grasp.pose.quat))[:3, 1]
            across = float(np.ptp(pts @ closing))
        if across > new.hand.width + 1e-9:
            return (f"{o.name} is {across:.2f} m across where the hand holds it, wider than the "
                    f"{new.hand.width:.3f} m its hand opens")
    return None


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
