"""One module per action kind: what each PDDL action of the domains means as motion.

=====================  ==================================================================
module                 kinds
=====================  ==================================================================
``goto_vkc``           ``goto-vkc``: the whole body to a named configuration
``pick_vkc``           ``pick-vkc``: whole-body reach of a grasp (with the look-ahead), attach
``place_vkc``          ``place-vkc``: a rigid object to its place pose, an articulated one to
                       a joint value (closed chain), detach
``move``               ``move`` (conventional): the base alone to a sampled base pose
``pick`` / ``place``   ``pick`` / ``place`` (conventional): the arm alone, base fixed
``open_close``         ``open`` / ``close`` (conventional): arm reach, arm-only closed chain
``push``               ``place-vkc`` / ``place`` of an object held through a tool: planar push
``tool_move``          ``move`` before a pick through a held tool
=====================  ==================================================================

Each module lists its kinds in ``KINDS``; :func:`default_kinds` registers those of every module of
this package, so a new kind is its domain schema plus one module here
(:class:`~vkc_up.motion.kinds.base.Kind` says what it declares). The shared steps are modules
without kinds: :mod:`.context` (what a kind plans on), :mod:`.strategy` (path planners),
:mod:`.reach`, :mod:`.ik_goals`, :mod:`.closed_chain`, :mod:`.conventional` (base sampling),
:mod:`.stages` (multi-stage kinds) and :mod:`.handoff` (typed hand-offs between actions).
"""

from __future__ import annotations

from vkc_up.motion.registry import KindRegistry, discover


def default_kinds() -> KindRegistry:
    """A registry of every kind of this package's modules."""
    return discover(KindRegistry(), __name__)
