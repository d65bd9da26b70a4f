"""One parsed form of a plan action, shared by the symbolic side (:mod:`vkc_up.domains`) and the
motion side (:mod:`vkc_up.motion`): ``"(pick-vkc drawer0 drawer0_closed vkc)"`` ->
``ActionCall("pick-vkc", ("drawer0", "drawer0_closed", "vkc"))``.

Both sides read a plan's action strings with :meth:`ActionCall.parse`, so they agree on what a
name and an argument are; each turns the :class:`ValueError` of a malformed string into its own
error (a planning error, a motion error) naming where the action came from.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_ACTION = re.compile(r"^\s*\(?\s*([A-Za-z][\w\-]*)((?:\s+[^\s()]+)*)\s*\)?\s*$")


@dataclass(frozen=True)
class ActionCall:
    """A plan action: its PDDL name (lower case) and its arguments."""

    name: str
    args: tuple[str, ...] = ()

    @classmethod
    def parse(cls, text: str) -> "ActionCall":
        """The action of ``text`` (parentheses optional, PDDL names are case-insensitive).

        Raises:
            ValueError: the text is not one PDDL action.
        """
        m = _ACTION.match(text or "") if isinstance(text, str) else None
        if not m:
            raise ValueError(f"cannot read action {text!r} (expected '(name arg1 arg2 ...)')")
        return cls(m.group(1).lower(), tuple(m.group(2).split()))

    @property
    def label(self) -> str:
        """The action as ``"(name arg1 ...)"``, for messages and results."""
        return f"({' '.join((self.name,) + self.args)})"
