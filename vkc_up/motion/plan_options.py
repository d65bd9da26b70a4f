"""The plan execution's options, in a module of their own that imports nothing heavy.

The pipeline's option groups take their defaults from here, and they are read when the command line
builds its parser, which must not import PyBullet or OMPL (as :mod:`vkc_up.motion.options` does).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PlanExecutionOptions:
    """How :meth:`~vkc_up.motion.actions.ActionRunner.execute_plan` retries and backtracks.

    Attributes:
        attempts: tries per action; a failed attempt leaves the scene unchanged and the next one
            draws new IK seeds and samples.
        budget_growth: attempt k of an action gets ``phase_budget_s * budget_growth ** (k - 1)``
            (a narrow passage may need more samples than the first attempt had time for).
        backtracks: when an action fails right after a pick, how often the pick is re-planned
            (another grasp configuration) before the action counts as failed.
        joint_goal_tolerance: an articulated place whose closed-chain motion stops short of the
            goal value but within this distance (rad or m; the authors' joint-goal tolerance is
            0.05) is planned to the value reached and counts as done, with a note saying by how
            much it fell short. 0 disables it.
    """

    attempts: int = 3
    budget_growth: float = 1.5
    backtracks: int = 2
    joint_goal_tolerance: float = 0.05
