"""The robot's self-collision pairs that are disabled, and why, derived from the kinematics alone.

The same two rules the motion layer's allowed-collision matrix applies to every body
(:mod:`vkc_up.kinematics.adjacency`), restricted to links with collision geometry: ``rigid`` (links
joined by fixed joints only never move relative to each other) and ``adjacent`` (across a movable
joint, the child's rigid group against the parent's: the joint's housings overlap). SRDF
``disable_collisions`` pairs come on top with the setup assistant's reason (``Adjacent``, ``Never``,
``Default``, ...), as seeds of the matrix; the derivation still runs.
"""

from __future__ import annotations

from dataclasses import dataclass

from vkc_up.kinematics import adjacency
from vkc_up.kinematics.tree import KinematicTree
from vkc_up.robots.model import RobotDescription


@dataclass(frozen=True)
class DisabledPair:
    """A link pair that is not checked for collision; ``reason`` says why."""

    link1: str
    link2: str
    reason: str


def kinematic_pairs(tree: KinematicTree) -> list[DisabledPair]:
    """The ``rigid`` and ``adjacent`` pairs among links with collision geometry."""
    joints = {j.child: (j.parent, j.type == "fixed") for j in tree.joint_order}
    solid = [n for n, link in tree.links.items() if link.collisions]
    return [DisabledPair(a, b, reason) for a, b, reason in adjacency.kinematic_pairs(joints, solid)]


def disabled_pairs(robot: RobotDescription) -> list[DisabledPair]:
    """SRDF pairs (reason ``srdf: <reason>``) then the kinematic pairs of the planning tree, each once."""
    seen: set[frozenset[str]] = set()
    out = []
    srdf = [DisabledPair(a, b, f"srdf: {r or 'no reason given'}") for a, b, r in robot.disabled_collisions]
    for p in [*srdf, *kinematic_pairs(robot.planning_tree())]:
        key = frozenset((p.link1, p.link2))
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out
