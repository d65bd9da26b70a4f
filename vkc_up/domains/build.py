""":func:`build_problem`: a task's planning problem in one encoding, as a unified-planning ``Problem``.

Importing this module imports both builders (and so unified-planning) and constructs UP's global
environment, whose factory imports UP's engines and every installed planner integration: the
one-time start-up cost of UP, paid here, when ``build_problem`` is imported, rather than inside the
first call -- so that a caller timing ``build_problem`` (``time_build_s``) measures the build, as it
did when ``import vkc_up`` paid that cost. :mod:`vkc_up.domains` imports this module only when
``build_problem`` is first used, so its other names stay free of UP.
"""

from __future__ import annotations

from unified_planning.environment import get_environment

from vkc_up.domains import ENCODINGS
from vkc_up.domains.conventional import build_conventional_problem
from vkc_up.domains.vkc import build_vkc_problem
from vkc_up.errors import TaskSpecError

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
    if encoding == "vkc":
        return build_vkc_problem(task)
    if encoding == "conventional":
        return build_conventional_problem(task)
    raise TaskSpecError(f"unknown domain encoding {encoding!r}; expected one of {', '.join(ENCODINGS)}")
