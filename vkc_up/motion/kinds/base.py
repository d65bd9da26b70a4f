"""What an action kind is: one PDDL action (name and arity) and how it becomes motion.

A kind is a small class in a module of :mod:`vkc_up.motion.kinds` (listed in the module's
``KINDS``). It declares

* ``name``, ``arity`` and ``form`` (its PDDL name, argument count, and the form for messages);
* :meth:`Kind.applies`: for a special case of an action (the place of an object held through a
  tool) the condition under which it takes over from the general kind of the same name, which
  knows nothing of it; a kind that overrides it is tried before those that do not;
* :meth:`Kind.plan`: the motion, on an :class:`~vkc_up.motion.kinds.context.ActionContext`
  (session, rng, options with the budget, the path-planner strategy, the hand-offs), returning an
  :class:`~vkc_up.motion.results.ActionResult`; bad input raises
  :class:`~vkc_up.errors.MotionError` naming the action;
* what plan execution asks of it (:mod:`vkc_up.motion.plan_exec`): :meth:`Kind.attempts` (its
  retries), :attr:`Kind.replans_when_next_fails` (a pick re-planned when the action after it
  fails) and :meth:`Kind.settle` (whether a failed attempt settles within the joint-goal
  tolerance).

A kind of several stages (approach, grasp, lift) composes them in :meth:`Kind.plan` with
:func:`~vkc_up.motion.kinds.stages.run_stages`, which returns one result over all their paths.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, NamedTuple

from vkc_up.errors import MotionError

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.budget import MotionBudget
    from vkc_up.motion.kinds.context import ActionContext
    from vkc_up.motion.results import ActionResult
    from vkc_up.motion.session import MotionSession
    from vkc_up.plan_text import ActionCall


class Settled(NamedTuple):
    """A failed attempt settled within the joint-goal tolerance: the new result, and a note saying
    what was accepted."""

    result: ActionResult
    note: str


class Kind:
    """An action kind (see the module docstring); subclasses set the class attributes and
    :meth:`plan`."""

    #: the PDDL action name (lower case), its number of arguments, and its form for messages
    name: ClassVar[str] = ""
    arity: ClassVar[int] = 0
    form: ClassVar[str] = ""
    #: when the action after this one fails, plan execution may roll this one back and plan it
    #: again (the grasp a pick chose decides whether the next motion is feasible)
    replans_when_next_fails: ClassVar[bool] = False

    def applies(self, session: MotionSession, call: ActionCall, next_call: ActionCall | None) -> bool:
        """Whether this kind runs ``call`` in the session's present state (a special case
        overrides it; the general kind of a name applies always)."""
        return True

    @classmethod
    def conditional(cls) -> bool:
        """The kind is a special case (it overrides :meth:`applies`)."""
        return cls.applies is not Kind.applies

    def run(self, ctx: ActionContext, call: ActionCall, next_call: ActionCall | None) -> ActionResult:
        """Check the arity, then :meth:`plan`."""
        if len(call.args) != self.arity:
            raise MotionError(f"{call.label}: expected {self.form or self.name}, got "
                              f"{len(call.args)} argument(s)")
        return self.plan(ctx, call.label, list(call.args), next_call)

    def plan(self, ctx: ActionContext, label: str, args: list[str],
             next_call: ActionCall | None) -> ActionResult:
        """The action's motion; on success the scene is at its end state."""
        raise NotImplementedError

    def attempts(self, budget: MotionBudget) -> int:
        """How many tries plan execution gives the action (attempt k runs with
        ``budget.for_attempt(k)`` evaluations)."""
        return budget.attempts

    def settle(self, ctx: ActionContext, call: ActionCall, failed: ActionResult,
               tol: float) -> Settled | None:
        """Whether the failed attempt ``failed`` settles within the joint-goal tolerance ``tol``
        (planned again to what it reached); None: it does not (the default)."""
        return None
