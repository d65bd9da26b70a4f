"""Action handlers by PDDL action name: how :meth:`~vkc_up.motion.actions.ActionRunner.execute`
finds the code that turns one plan action into a motion problem.

A handler is ``handler(runner, label, args, next_action) -> ActionResult``: ``label`` is the action
as ``"(name arg1 ...)"`` (for messages and the result), ``args`` its arguments, ``next_action`` the
plan's following action (or None). A handler may be registered with a condition
``when(runner, args, next_action) -> bool``: for one action name, the first registered handler whose
condition holds (or that has none) runs. That is how a special case of an action (the place of an
object held through a tool, :mod:`vkc_up.motion.tool_use`) takes over from the general handler
without the general handler knowing of it.

A handler may also say how a failed attempt settles within the plan's joint-goal tolerance
(``settle(runner, label, args, failed, tol) -> (ActionResult, note) | None``): plan execution asks the
action's handler, and names no action itself.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Optional

from vkc_up.errors import MotionError

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.results import ActionResult

Handler = Callable[..., "ActionResult"]
Condition = Callable[..., bool]
#: ``settle(runner, label, args, failed, tol) -> (result, note) | None`` (see the module docstring)
Settler = Callable[..., "tuple[ActionResult, str] | None"]

_ACTION = re.compile(r"^\s*\(?\s*([A-Za-z][\w\-]*)((?:\s+[^\s()]+)*)\s*\)?\s*$")


def parse_action(action: str) -> tuple[str, list[str]]:
    """``"(pick-vkc drawer0 drawer0_closed vkc)"`` -> ``("pick-vkc", ["drawer0", ...])``.

    Raises:
        MotionError: the text is not one PDDL action.
    """
    m = _ACTION.match(action or "")
    if not m:
        raise MotionError(f"cannot read action {action!r} (expected '(name arg1 arg2 ...)')")
    return m.group(1).lower(), m.group(2).split()


def check_arity(label: str, args: list[str], n: int, form: str) -> None:
    """Raise MotionError naming the action unless it has ``n`` arguments (``form`` shows them)."""
    if len(args) != n:
        raise MotionError(f"{label}: expected {form}, got {len(args)} argument(s)")


def held_object(session, label: str, name: str):
    """The spec of ``name``, which the chain must hold; MotionError naming the action otherwise."""
    obj = session.object_spec(name, label)
    if obj.name not in session.vkc.attached:
        raise MotionError(f"{label}: object {obj.name!r} is not held "
                          f"(held: {', '.join(session.vkc.attached) or 'nothing'})")
    return obj


def task_place(session, label: str, name: str):
    """The task's place ``name``; MotionError naming the action if the task has none."""
    try:
        return session.task.place(name)
    except Exception:
        raise MotionError(f"{label}: no place {name!r} in task {session.task.name!r}") from None


@dataclass(frozen=True)
class _Entry:
    handler: Handler
    when: Optional[Condition]
    settle: Optional[Settler] = None


class HandlerRegistry:
    """Action name -> handlers, each with an optional condition (see the module docstring)."""

    def __init__(self) -> None:
        self._entries: dict[str, list[_Entry]] = {}

    def register(self, name: str, handler: Handler, *, when: Condition | None = None,
                 settle: Settler | None = None) -> None:
        """Add ``handler`` for action ``name`` (lower case), after the ones registered before;
        ``settle``: how its failed attempt settles within the joint-goal tolerance (None: never)."""
        self._entries.setdefault(name.lower(), []).append(_Entry(handler, when, settle))

    def names(self) -> list[str]:
        """The action names that have a handler, in registration order."""
        return list(self._entries)

    def resolve(self, name: str, label: str, runner, args: list[str],
                next_action: str | None) -> Handler:
        """The handler that runs the action ``name``.

        Raises:
            MotionError: no handler for ``name`` (the message names the action and the known ones).
        """
        return self._entry(name, label, runner, args, next_action).handler

    def settler(self, name: str, label: str, runner, args: list[str],
                next_action: str | None) -> Settler | None:
        """How the handler that runs ``name`` settles a failed attempt (None: it does not)."""
        return self._entry(name, label, runner, args, next_action).settle

    def _entry(self, name: str, label: str, runner, args: list[str], next_action: str | None) -> _Entry:
        for e in self._entries.get(name, ()):
            if e.when is None or e.when(runner, args, next_action):
                return e
        raise MotionError(f"{label}: unknown action {name!r} (known: {', '.join(self.names())})")
