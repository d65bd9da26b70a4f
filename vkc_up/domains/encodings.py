""":func:`build_model`: a task's planning problem in one encoding, as a UP-free
:class:`~vkc_up.domains.lifted.TaskModel` (what the command line writes to PDDL and
:func:`~vkc_up.domains.build.build_problem` converts to unified-planning).
"""

from __future__ import annotations

from vkc_up.domains import ENCODINGS
from vkc_up.domains.lifted import TaskModel
from vkc_up.errors import TaskSpecError

__all__ = ["build_model"]


def build_model(task, encoding: str = "vkc") -> TaskModel:
    """The planning task of ``task`` (a :class:`~vkc_up.scene.TaskSpec`) in ``encoding``.

    Args:
        task: a :class:`~vkc_up.scene.TaskSpec`.
        encoding: ``"vkc"`` (paper Section IV) or ``"conventional"`` (paper Table I, non-VKC).

    Raises:
        TaskSpecError: unknown encoding, or the task lacks what the encoding needs.
    """
    if encoding == "vkc":
        from vkc_up.domains.vkc import vkc_model

        return vkc_model(task)
    if encoding == "conventional":
        from vkc_up.domains.conventional import conventional_model

        return conventional_model(task)
    raise TaskSpecError(f"unknown domain encoding {encoding!r}; expected one of {', '.join(ENCODINGS)}")
