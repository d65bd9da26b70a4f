"""Problem builders for the VKC and conventional encodings (the task generators, which lay scenes
out from the robot's reach, are :mod:`vkc_up.scene.generators`).

- :func:`build_model` (``task``, ``"vkc"`` | ``"conventional"``) -> :class:`~vkc_up.domains.lifted.TaskModel`,
  our own UP-free task model (in :mod:`vkc_up.domains.encodings`), written to PDDL by
  :func:`vkc_up.domains.lifted_pddl.to_pddl`;
- :func:`build_problem` (same arguments) -> :class:`unified_planning.model.Problem`
  (in :mod:`vkc_up.domains.build`, through :func:`vkc_up.domains.lifted_up.to_up`);
- :mod:`vkc_up.domains.vkc` (:func:`build_vkc_problem`), :mod:`vkc_up.domains.conventional`
  (:func:`build_conventional_problem`);
- :mod:`vkc_up.domains.pddl_export` (PDDL file names, UP's PDDL text of a problem), :mod:`vkc_up.domains.export_samples`
  (regenerates ``pddl/``), :mod:`vkc_up.domains.features` (which UP features each part uses),
  :mod:`vkc_up.domains.summary` (:func:`describe_problem`: actions and predicates, paper Table I).
"""

from __future__ import annotations

from vkc_up.lazy import lazy_attributes

ENCODINGS = ("vkc", "conventional")

#: public name -> the module that defines it, imported on first use (module ``__getattr__``):
#: ``build_problem`` imports unified-planning, whose start-up costs seconds (see
#: :mod:`vkc_up.domains.build`), so that ``ENCODINGS`` or ``build_model`` does not pay for it.
_LAZY = {
    "build_model": "vkc_up.domains.encodings",
    "build_problem": "vkc_up.domains.build",
    "build_conventional_problem": "vkc_up.domains.conventional",
    "DomainSummary": "vkc_up.domains.summary",
    "describe_problem": "vkc_up.domains.summary",
    "build_vkc_problem": "vkc_up.domains.vkc",
}




__all__ = [
    "DomainSummary",
    "ENCODINGS",
    "build_conventional_problem",
    "build_model",
    "build_problem",
    "build_vkc_problem",
    "describe_problem",
]

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, __all__)
