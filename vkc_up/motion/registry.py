"""Action kinds by PDDL action name: how :meth:`~vkc_up.motion.actions.ActionRunner.execute`
finds the :class:`~vkc_up.motion.kinds.base.Kind` that turns one plan action into motion.

For one name, the kinds that are special cases (they override ``applies``) are tried first, in
registration order, then the general ones: the first whose condition holds runs. That is how the
place of an object held through a tool (:mod:`vkc_up.motion.kinds.push`) takes over from the
general place without the general place knowing of it. :func:`discover` registers every kind of
the modules of a package (their ``KINDS``), so a new kind is one new module.
"""

from __future__ import annotations

import importlib
import pkgutil
from typing import Protocol

from vkc_up.errors import MotionError
from vkc_up.plan_text import ActionCall


class Kind(Protocol):
    """What the registry needs of a :class:`~vkc_up.motion.kinds.base.Kind` (the registry sits
    below the kinds)."""

    name: str

    @classmethod
    def conditional(cls) -> bool: ...

    def applies(self, session, call: ActionCall, next_call: ActionCall | None) -> bool: ...


def parse_call(action: str) -> ActionCall:
    """The :class:`~vkc_up.plan_text.ActionCall` of an action string.

    Raises:
        MotionError: the text is not one PDDL action.
    """
    try:
        return ActionCall.parse(action)
    except ValueError as err:
        raise MotionError(str(err)) from None


def parse_action(action: str) -> tuple[str, list[str]]:
    """``"(pick-vkc drawer0 drawer0_closed vkc)"`` -> ``("pick-vkc", ["drawer0", ...])``
    (:func:`parse_call` as a pair)."""
    call = parse_call(action)
    return call.name, list(call.args)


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


class KindRegistry:
    """Action name -> kinds (see the module docstring)."""

    def __init__(self) -> None:
        self._kinds: dict[str, list[Kind]] = {}

    def register(self, kind: Kind) -> Kind:
        """Add ``kind`` for its action name, after the ones of its sort registered before."""
        if not kind.name:
            raise MotionError(f"kind {type(kind).__name__} declares no action name")
        self._kinds.setdefault(kind.name.lower(), []).append(kind)
        return kind

    def names(self) -> list[str]:
        """The action names that have a kind, in registration order."""
        return list(self._kinds)

    def kinds(self, name: str) -> list[Kind]:
        """The kinds of action ``name`` in the order they are tried."""
        ks = self._kinds.get(name.lower(), [])
        return [k for k in ks if k.conditional()] + [k for k in ks if not k.conditional()]

    def resolve(self, session, call: ActionCall, next_call: ActionCall | None = None) -> Kind:
        """The kind that runs ``call`` in the session's present state.

        Raises:
            MotionError: no kind for the name (the message names the action and the known ones).
        """
        for k in self.kinds(call.name):
            if k.applies(session, call, next_call):
                return k
        raise MotionError(f"{call.label}: unknown action {call.name!r} "
                          f"(known: {', '.join(self.names())})")


def discover(registry: KindRegistry, package: str) -> KindRegistry:
    """Register the kinds (``KINDS``: kind classes) of every module of ``package``, modules in
    name order."""
    pkg = importlib.import_module(package)
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        mod = importlib.import_module(f"{package}.{info.name}")
        for cls in getattr(mod, "KINDS", ()):
            registry.register(cls())
    return registry
