"""The plan execution's options, in a module of their own that imports nothing heavy.

The pipeline's option groups take their defaults from here, and they are read when the command line
builds its parser, which must not import PyBullet or OMPL (as :mod:`vkc_up.motion.options` does).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PlanExecutionOptions:
    """How :meth:`~vkc_up.motion.actions.ActionRunner.execute_plan` settles an articulated place.

    The retries and backtracks are the runner's :class:`~vkc_up.motion.budget.MotionBudget`
    (``attempts``, ``growth``, ``backtracks``): one budget, in one place.

    Attributes:
        joint_goal_tolerance: an articulated place whose closed-chain motion stops short of the
            goal value but within this distance (rad or m; the authors' joint-goal tolerance is
            0.05) is planned to the value reached and counts as done, with a note saying by how
            much it fell short. 0 disables it.
    """

    joint_goal_tolerance: float = 0.05
