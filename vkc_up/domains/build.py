""":func:`build_problem`: a task's planning problem in one encoding, as a unified-planning ``Problem``.

The encodings build a UP-free :class:`~vkc_up.domains.lifted.TaskModel`
(:func:`~vkc_up.domains.encodings.build_model`), converted here by :func:`~vkc_up.domains.lifted_up.to_up`.
Importing this module imports unified-planning and constructs UP's global environment, whose factory imports UP's engines and every installed planner integration: the
one-time start-up cost of UP, paid here, when ``build_problem`` is imported, rather than inside the
first call -- so that a caller timing ``build_problem`` (``time_build_s``) measures the build, as it
did when ``import vkc_up`` paid that cost. :mod:`vkc_up.domains` imports this module only when
``build_problem`` is first used, so its other names stay free of UP.
"""

from __future__ import annotations

from unified_planning.environment import get_environment

from vkc_up.domains.encodings import build_model
from vkc_up.domains.lifted_up import to_up

get_environment()

__all__ = ["build_problem"]


def build_problem(task, encoding: str = "vkc"):
    """Build the planning problem of ``task`` in ``encoding`` (``"vkc"`` or ``"conventional"``).

    Args:
        task: a :class:`~vkc_up.scene.TaskSpec`.
        encoding: ``"vkc"`` (paper Section IV) or ``"conventional"`` (paper Table I, non-VKC).

    Raises:
        TaskSpecError: unknown encoding, or the task lacks what the encoding needs.
    """
    return to_up(build_model(task, encoding))
