"""Which optional parts of the encodings a task needs.

The builders emit only what a task uses, so the rearrangement domain stays the paper's plain STRIPS
domain (Section IV, Fig. 4b/c) while the arena task adds the tool and articulated-object machinery.

UP features each part brings (what a planner without them must compile away, e.g. with UP's
``ConditionalEffectsRemover``, ``DisjunctiveConditionsRemover``, ``QuantifiersRemover`` or by grounding):

==========================  ==================================================================
part                        UP problem-kind features
==========================  ==================================================================
always                      ``NEGATIVE_CONDITIONS`` (``not occupied``), flat typing
tools (``ToolObj``)         ``DISJUNCTIVE_CONDITIONS`` (implications on static fluents),
                            ``CONDITIONAL_EFFECTS`` (whether a pick frees the hand)
containers (``ContainSpace``) ``CONDITIONAL_EFFECTS`` + ``FORALL_EFFECTS`` (opening an object makes
                            every place it contains ``Accessible``)
conventional ``move``       ``EQUALITIES`` (``?from != ?to``)
==========================  ==================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

from vkc_up.scene.spec import TaskSpec


@dataclass(frozen=True)
class Features:
    """Optional parts of an encoding.

    Attributes:
        tools: the task has a tool object or a tool-only place (``ToolObj``, ``ToolReachable``,
            ``XYPlane``, tool-in-hand).
        articulated: the task has an articulated object (``ArtiObj``; conventional ``open``/``close``).
        containers: an articulated object contains places (``ContainSpace``, ``OpenState``, ``Accessible``).
        valid_states: some object may not go to some state (``ValidState``): articulated objects or
            ``accepts`` lists.
        configs: the robot has named configurations (``goto-vkc`` and ``vkcState``).
    """

    tools: bool
    articulated: bool
    containers: bool
    valid_states: bool
    configs: bool

    @classmethod
    def of(cls, task: TaskSpec) -> "Features":
        articulated = any(o.kind == "articulated" for o in task.objects)
        return cls(
            tools=any(o.kind == "tool" for o in task.objects) or any(p.tool_only for p in task.places),
            articulated=articulated,
            containers=any(o.contains for o in task.objects),
            valid_states=articulated or any(p.accepts for p in task.places),
            configs=bool(task.robot.configs) or task.goal_robot is not None,
        )
