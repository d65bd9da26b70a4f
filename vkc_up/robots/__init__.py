"""Robots as data: a robot file (YAML: URDF, optional SRDF, group, tool frame, virtual base, postures)
read into a :class:`~vkc_up.robots.description.RobotDescription`, and what is computed from one (the
reach model :mod:`vkc_up.robots.reach`, the collision pairs :mod:`vkc_up.robots.pairs`, where task
generators put tables and base poses for it :mod:`vkc_up.robots.layout`).

The package sits above :mod:`vkc_up.kinematics` and below motion, timing and the pipeline, which take
a description instead of robot-specific constants.
"""

from vkc_up.robots.description import SHIPPED_DIR, load_robot, robot_file, shipped_robots, task_robot
from vkc_up.robots.model import RobotDescription, ToolFrame

__all__ = ["SHIPPED_DIR", "RobotDescription", "ToolFrame", "load_robot", "robot_file", "shipped_robots",
           "task_robot"]
