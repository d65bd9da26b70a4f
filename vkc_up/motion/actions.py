"""From task plan to motion (paper Section IV-A, Fig. 3): the action runner.

:class:`ActionRunner` turns plan actions into motion on a
:class:`~vkc_up.motion.session.MotionSession`: :meth:`ActionRunner.execute` parses the action
(:class:`~vkc_up.plan_text.ActionCall`, the form the domains read too), looks its kind up in a
:class:`~vkc_up.motion.registry.KindRegistry` (default: every kind of
:mod:`vkc_up.motion.kinds`, one module each) and runs it on a fresh
:class:`~vkc_up.motion.kinds.context.ActionContext` (session, random generator, the options with
this attempt's budget, the path-planner strategy, the typed hand-offs between actions).
The path planner is a strategy object (:class:`~vkc_up.motion.kinds.strategy.SamplingPlanner`:
RRT-Connect and the closed-chain continuation; the trajectory optimiser
:class:`~vkc_up.motion.trajopt.backend.TrajOptPlanner`), so a kind plans the same way on either.

:meth:`ActionRunner.execute_plan` runs a whole plan with retries, a joint-goal tolerance and
backtracking (:mod:`vkc_up.motion.plan_exec`), as the pipeline does, asking each kind what it
allows.

Every action returns an :class:`~vkc_up.motion.results.ActionResult`. Bad input (an object not in
the scene, placing an object the robot does not hold, unknown action or state) raises
:class:`~vkc_up.errors.MotionError` naming the action. A planning failure (no IK, timeout, start or
goal in collision, constraint violated) raises MotionError too when ``MotionOptions.strict`` is set,
otherwise it is returned as an unsuccessful result with its
:class:`~vkc_up.motion.results.FailureCause`. The scene is changed only by a successful action.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Callable, Sequence

import numpy as np

from vkc_up.motion.budget import Start
from vkc_up.motion.ik import quat_to_matrix
from vkc_up.motion.kinds import default_kinds
from vkc_up.motion.kinds.base import Kind, Settled
from vkc_up.motion.kinds.context import ActionContext
from vkc_up.motion.kinds.handoff import Handoff
from vkc_up.motion.kinds.strategy import PathPlanner, SamplingPlanner
from vkc_up.motion.options import MotionOptions
from vkc_up.motion.plan_exec import PlanExecution, PlanExecutor, PlanStep
from vkc_up.motion.plan_options import PlanExecutionOptions
from vkc_up.motion.registry import KindRegistry, parse_action, parse_call
from vkc_up.motion.results import ActionResult
from vkc_up.motion.session import MotionSession

__all__ = ["ActionRunner", "MotionOptions", "PlanExecutionOptions", "default_kinds",
           "parse_action", "rotation_angle"]


class ActionRunner:
    """Instantiates plan actions on a :class:`MotionSession` (see the module docstring).

    Args:
        session: the scene.
        options: :class:`MotionOptions`.
        seed: seed of the ``numpy.random.default_rng`` used for IK seeds and OMPL.
        kinds: the :class:`~vkc_up.motion.registry.KindRegistry` (default:
            :func:`~vkc_up.motion.kinds.default_kinds`).
        planner: the path-planner strategy (default: :class:`SamplingPlanner`).

    Attributes:
        history: every result :meth:`execute` returned, in order.
        handoff: what one action hands on to a later one
            (:class:`~vkc_up.motion.kinds.handoff.Handoff`).
    """

    def __init__(self, session: MotionSession, options: MotionOptions | None = None,
                 seed: int = 0, kinds: KindRegistry | None = None,
                 planner: PathPlanner | None = None) -> None:
        self.session = session
        self.options = options or MotionOptions()
        self.rng = np.random.default_rng(seed)
        self.kinds = kinds or default_kinds()
        self.planner = planner or SamplingPlanner()
        self.history: list[ActionResult] = []
        self.handoff = Handoff()

    @property
    def motion(self) -> str:
        """The path planner's name (``rrt``, ``trajopt``)."""
        return self.planner.name

    def context(self, options: MotionOptions | None = None) -> ActionContext:
        """A fresh context on this runner's session, generator, strategy and hand-offs, with
        ``options`` (default: the runner's) in effect."""
        return ActionContext(self.session, options or self.options, self.rng, self.planner,
                             self.handoff)

    def start(self) -> Start:
        """A start on the run's work meter (evaluations and seconds since)."""
        return Start.now(self.session.world.meter)

    def kind_for(self, action: str, next_action: str | None = None) -> Kind:
        """The kind that runs ``action`` in the present state.

        Raises:
            MotionError: the text is not an action, or no kind runs it.
        """
        call = parse_call(action)
        return self.kinds.resolve(self.session, call, _next_call(next_action))

    def execute(self, action: str, next_action: str | None = None, *,
                evaluations: int | None = None, strict: bool | None = None) -> ActionResult:
        """Instantiate and plan one action; on success the scene moves to its end state.

        Args:
            action: the PDDL action, e.g. ``"(pick-vkc drawer0 drawer0_closed vkc)"``.
            next_action: the plan's following action, if any (the pick look-ahead and the move
                before a pick through a tool use it).
            evaluations: this call's budget in evaluations (default ``options.budget.evaluations``).
            strict: this call's strictness (default ``options.strict``).

        Raises:
            MotionError: bad input (the message names the action), an unknown action, or a
                planning failure when strict.
        """
        call = parse_call(action)
        nxt = _next_call(next_action)
        kind = self.kinds.resolve(self.session, call, nxt)
        res = kind.run(self.context(self._options(evaluations, strict)), call, nxt)
        self.history.append(res)
        return res

    def settle(self, action: str, failed: ActionResult, tol: float) -> Settled | None:
        """Whether the action's kind settles its failed attempt ``failed`` within the joint-goal
        tolerance ``tol`` (planned again, non-strictly, to what it reached); None if not."""
        call = parse_call(action)
        kind = self.kinds.resolve(self.session, call, None)
        return kind.settle(self.context(self._options(None, False)), call, failed, tol)

    def _options(self, evaluations: int | None, strict: bool | None) -> MotionOptions:
        changes: dict = {} if strict is None else {"strict": strict}
        if evaluations is not None:
            changes["budget"] = replace(self.options.budget, evaluations=int(evaluations))
        return replace(self.options, **changes) if changes else self.options

    def execute_plan(self, plan: Sequence[str], options: PlanExecutionOptions | None = None,
                     on_step: Callable[[PlanStep], None] | None = None) -> PlanExecution:
        """Execute a plan's actions in order with retries, the joint-goal tolerance and
        backtracking (:mod:`vkc_up.motion.plan_exec`); stops after the first action that fails.

        Failures do not raise (the attempts run non-strictly); the returned
        :class:`~vkc_up.motion.plan_exec.PlanExecution` iterates over the results of the actions
        that ran (the last one failed if the plan did not succeed).
        """
        return PlanExecutor(self, options, on_step).run(plan)


def _next_call(next_action: str | None):
    """The following action's parsed form (None if there is none or it does not parse: only the
    action itself must be readable)."""
    if not next_action:
        return None
    try:
        return parse_call(next_action)
    except Exception:
        return None


def rotation_angle(q1: Sequence[float], q2: Sequence[float]) -> float:
    """Angle (rad) between two orientations given as quaternions (x, y, z, w)."""
    r = quat_to_matrix(q1) @ quat_to_matrix(q2).T
    return float(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))
