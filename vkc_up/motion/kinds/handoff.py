"""What one action hands on to a later one, typed: the pick's closed-chain path for the place that
moves the object, and the conventional base sampling's arm plans for the reach and operate after
the ``move``.

Every entry is *taken* by the action that uses it (used or not), so a retry or a later action never
sees a plan made for another attempt.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np


@dataclass(frozen=True)
class ChainPlan:
    """A closed-chain path planned before the object was picked (the look-ahead, the baseline's
    base sampling): rows over ``names``, the robot joints then the object joint in the object's
    own convention."""

    rows: np.ndarray
    names: tuple[str, ...]


@dataclass(frozen=True)
class ArmPlan:
    """The base sampling's entry for one base pose: the whole-body grasp configuration and the
    arm-only operate paths ``(object value, rows, names)`` verified from it."""

    grasp: dict[str, float]
    paths: tuple[tuple[float, np.ndarray, list[str]], ...]


@dataclass
class BaselineState:
    """What the conventional actions of one run hand on.

    Attributes:
        presampled: ``base_<state>`` symbol -> pre-sampled :class:`ArmPlan` entries
            (:func:`~vkc_up.motion.kinds.conventional.presample_bases`); a ``move`` to that symbol
            drives to one of them instead of sampling.
        base_plans: base key (:func:`~vkc_up.motion.kinds.conventional.base_key`) -> the
            :class:`ArmPlan` of each base pose the last sampling returned.
        arm_plan: the entry of the base pose the last ``move`` reached (None if none, or once used).
    """

    presampled: dict[str, list[ArmPlan]] = field(default_factory=dict)
    base_plans: dict[tuple, ArmPlan] = field(default_factory=dict)
    arm_plan: ArmPlan | None = None

    def take_arm_plan(self) -> ArmPlan | None:
        """The arm plan of the base the last ``move`` reached, used up."""
        plan, self.arm_plan = self.arm_plan, None
        return plan


@dataclass
class Handoff:
    """The typed hand-offs of one run (see the module docstring)."""

    chain_plans: dict[str, ChainPlan] = field(default_factory=dict)
    baseline: BaselineState = field(default_factory=BaselineState)

    def keep_chain_plan(self, obj: str, plan: ChainPlan) -> None:
        self.chain_plans[obj] = plan

    def chain_plan(self, obj: str) -> ChainPlan | None:
        """The closed-chain plan kept for ``obj`` (still kept)."""
        return self.chain_plans.get(obj)

    def take_chain_plan(self, obj: str) -> ChainPlan | None:
        """The closed-chain plan kept for ``obj``, used up."""
        return self.chain_plans.pop(obj, None)

