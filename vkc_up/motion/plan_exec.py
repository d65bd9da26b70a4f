"""Plan execution: every action of a plan in order, with retries, a joint-goal tolerance and
backtracking (:meth:`~vkc_up.motion.actions.ActionRunner.execute_plan`).

Plan execution names no action: it asks each action's kind
(:class:`~vkc_up.motion.kinds.base.Kind`).

* **Retries.** An action gets the tries its kind allows (:meth:`Kind.attempts
  <vkc_up.motion.kinds.base.Kind.attempts>`, by default ``budget.attempts`` of the runner's
  :class:`~vkc_up.motion.budget.MotionBudget`); attempt k runs with ``budget.for_attempt(k)``
  evaluations (a narrow passage may need more samples than the first attempt had). A failed
  attempt leaves the scene unchanged, the next draws new IK seeds and samples. An action that
  cannot be posed in this state (bad input, :class:`~vkc_up.errors.MotionError`) is not retried.
* **Joint-goal tolerance.** When every try failed, the kind says whether the last one settles
  within ``joint_goal_tolerance`` (:meth:`Kind.settle <vkc_up.motion.kinds.base.Kind.settle>`:
  an articulated place that stopped short of its goal value is planned to the value reached and
  counts as done, with a note saying by how much it fell short).
* **Backtracking.** When an action fails right after one whose kind is re-planned then
  (:attr:`Kind.replans_when_next_fails <vkc_up.motion.kinds.base.Kind.replans_when_next_fails>`:
  the picks), that action is rolled back and planned again (new IK goals and samples: the grasp
  configuration decides whether e.g. a drawer can be pulled out without the base hitting the
  table behind it), up to ``budget.backtracks`` times.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Sequence

from vkc_up.errors import MotionError
from vkc_up.motion.plan_options import PlanExecutionOptions
from vkc_up.motion.results import ActionResult, FailureCause


@dataclass
class PlanStep:
    """What happened to one action of a plan.

    Attributes:
        action: the PDDL action string.
        result: the successful result, or the last failed one (a failed result with the reason
            when the action could not be posed at all).
        reason: why it failed ("" on success).
        attempts: tries made (all of them, including those after a backtrack).
        backtracks: times the pick before this action was re-planned because this action failed.
        note: what the result does not say (e.g. a place accepted within the joint-goal tolerance).
        time_s: wall time of this action's planning, backtracks included.
        evaluations: the evaluations it spent, backtracks included (the count budgets bound).
        kind: the :class:`~vkc_up.motion.kinds.base.Kind` that ran it (None if none could).
    """

    action: str
    result: ActionResult | None = None
    reason: str = ""
    attempts: int = 0
    backtracks: int = 0
    note: str = ""
    time_s: float = 0.0
    evaluations: int = 0
    kind: Any = None

    @property
    def success(self) -> bool:
        return self.result is not None and self.result.success


@dataclass
class PlanExecution:
    """The steps of a plan that ran, in order, up to and including the first failure.

    Iterating (and indexing) gives each step's :class:`~vkc_up.motion.results.ActionResult`.
    """

    steps: list[PlanStep] = field(default_factory=list)
    n_actions: int = 0

    @property
    def results(self) -> list[ActionResult]:
        return [st.result for st in self.steps]

    @property
    def success(self) -> bool:
        """Every action of the plan ran and succeeded."""
        return len(self.steps) == self.n_actions and all(st.success for st in self.steps)

    def __iter__(self) -> Iterator[ActionResult]:
        return iter(self.results)

    def __len__(self) -> int:
        return len(self.steps)

    def __getitem__(self, i):
        return self.results[i]


def _snapshot(session):
    """The scene before a step: configuration, allowed collisions, what is held, and where each
    object not held is (a pick rolled back puts it there again)."""
    held = list(session.vkc.attached)
    poses = {o: session.vkc.object_pose(o) for o in session.vkc.objects if o not in held}
    return dict(session.vkc.q), session.world.acm.copy(), held, poses


class PlanExecutor:
    """Runs a plan on a runner (see the module docstring).

    Args:
        runner: the :class:`~vkc_up.motion.actions.ActionRunner`.
        options: :class:`PlanExecutionOptions`.
        on_step: called with each :class:`PlanStep` once its motion is planned or has failed.
    """

    def __init__(self, runner, options: PlanExecutionOptions | None = None,
                 on_step: Callable[[PlanStep], None] | None = None) -> None:
        self.runner = runner
        self.options = options or PlanExecutionOptions()
        self.on_step = on_step

    def run(self, plan: Sequence[str]) -> PlanExecution:
        """Plan every action in order; stop after the first that fails."""
        plan = list(plan)
        out = PlanExecution(n_actions=len(plan))
        snaps: list = []  # the scene before each successful step
        tol = self.options.joint_goal_tolerance
        budget = self.runner.options.budget
        for k, action in enumerate(plan):
            t0 = self.runner.start()
            step = PlanStep(action)
            snap = _snapshot(self.runner.session)
            nxt = plan[k + 1] if k + 1 < len(plan) else None
            self.attempt(step, None, nxt, tol)
            while not step.success and k > 0 and step.backtracks < budget.backtracks and \
                    out.steps[-1].kind is not None and out.steps[-1].kind.replans_when_next_fails:
                step.backtracks += 1
                if not self._replan(out.steps[-1], snaps[-1], action):
                    break
                snap = _snapshot(self.runner.session)
                self.attempt(step, None, nxt, tol)
            step.time_s, step.evaluations = t0.seconds(), t0.spent()
            out.steps.append(step)
            if self.on_step is not None:
                self.on_step(step)
            if not step.success:
                break
            snaps.append(snap)
        return out

    def _replan(self, prev: PlanStep, snap, action: str) -> bool:
        """Roll ``prev`` (a pick) back and plan it again (one attempt, then all of them); False if
        it no longer succeeds (the scene is then as before it)."""
        q, acm, held_before, poses = snap
        picked = [o for o in prev.result.state_after.held if o not in held_before]
        name = picked[0] if picked else ""
        self.runner.session.undo_pick(name, q, acm, poses.get(name))
        first = prev.result
        self.attempt(prev, 1, action)
        if not prev.success:
            self.attempt(prev, None, action)
        if not prev.success:
            prev.result, prev.reason = first, ""  # the plan so far keeps the pick it had
            return False
        return True

    def attempt(self, step: PlanStep, attempts: int | None, next_action: str | None,
                joint_tolerance: float = 0.0) -> None:
        """Up to ``attempts`` tries of ``step.action`` (None: as many as its kind allows), attempt
        k with ``budget.for_attempt(k)`` evaluations; then, if every try failed, the joint-goal
        tolerance."""
        runner = self.runner
        budget = runner.options.budget
        res = None
        try:
            step.kind = runner.kind_for(step.action, next_action)
        except MotionError as err:  # no kind runs it: one try, not retried
            step.attempts += 1
            _unposed(step, err)
            return
        for k in range(1, (step.kind.attempts(budget) if attempts is None else attempts) + 1):
            step.attempts += 1
            try:
                res = runner.execute(step.action, next_action, evaluations=budget.for_attempt(k),
                                     strict=False)
            except MotionError as err:  # cannot be posed in this state: not retried
                _unposed(step, err)
                return
            step.result = res
            if res.success:
                step.reason = ""
                return
            step.reason = res.reason
        if res is not None and joint_tolerance > 0:
            settle_within_tolerance(runner, step, res, joint_tolerance)


def _unposed(step: PlanStep, err: MotionError) -> None:
    step.reason = str(err)
    step.result = ActionResult(step.action, "", False, str(err), cause=FailureCause.BAD_INPUT)


def settle_within_tolerance(runner, step: PlanStep, failed: ActionResult, tol: float) -> None:
    """Ask the action's kind whether its failed attempt ``failed`` settles within ``tol``
    (:meth:`~vkc_up.motion.kinds.base.Kind.settle`); on success ``step`` gets the new result and
    the kind's note, otherwise it is left as it is."""
    try:
        settled = runner.settle(step.action, failed, tol)
    except MotionError:
        return
    if settled is None:
        return
    step.note = f"{settled.note} (reason it stopped: {step.reason})"
    step.reason = ""
    step.result = settled.result
