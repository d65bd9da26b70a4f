"""unified-planning problem builders for the VKC and conventional encodings, and task generators.

- :func:`build_problem` (``task``, ``"vkc"`` | ``"conventional"``) -> :class:`unified_planning.model.Problem`;
- :mod:`vkc_up.domains.vkc` (:func:`build_vkc_problem`), :mod:`vkc_up.domains.conventional`
  (:func:`build_conventional_problem`);
- :mod:`vkc_up.domains.generators`: :func:`rearrange`, :func:`drawer`, :func:`door`, :func:`arena`,
  :func:`get_task`;
- :mod:`vkc_up.domains.actions`: :func:`parse_plan` resolves plan strings against the task spec (object,
  place or joint state, base pose, the tool an object is held through) for the motion side;
- :mod:`vkc_up.domains.pddl_export` (atomic PDDL export), :mod:`vkc_up.domains.export_samples`
  (regenerates ``pddl/``), :mod:`vkc_up.domains.features` (which UP features each part uses),
  :mod:`vkc_up.domains.summary` (:func:`describe_problem`: actions and predicates, paper Table I).
"""

from __future__ import annotations

from vkc_up.domains.actions import SymbolicAction, parse_plan
from vkc_up.domains.conventional import build_conventional_problem
from vkc_up.domains.generators import TASKS, arena, door, drawer, get_task, rearrange
from vkc_up.domains.summary import DomainSummary, describe_problem
from vkc_up.domains.vkc import build_vkc_problem
from vkc_up.errors import TaskSpecError

ENCODINGS = ("vkc", "conventional")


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


__all__ = [
    "DomainSummary",
    "ENCODINGS",
    "SymbolicAction",
    "TASKS",
    "arena",
    "build_conventional_problem",
    "build_problem",
    "build_vkc_problem",
    "describe_problem",
    "door",
    "drawer",
    "get_task",
    "parse_plan",
    "rearrange",
]
