"""Self-collision of a robot description in the postures it will be asked to hold, as the demo sees it.

:func:`posture_collisions` builds the same PyBullet scene the motion session builds for the robot
alone (the exported VKC body, the robot file's disabled pairs, the derived allowed-collision matrix
with the session's seed) and lists, per named posture, the colliding link pairs and their depth. So a
posture it passes is one the demo's "start in collision" check passes too. PyBullet's C-level
warnings (unknown URDF tags, missing inertia) are kept off stdout and stderr by
:meth:`~vkc_up.motion.world.World.add_urdf`.
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from vkc_up.motion.acm import LinkRef
from vkc_up.motion.scene_bodies import VKC_BODY, SceneBodies
from vkc_up.motion.world import Contact, World, WorldOptions

#: The body name of the robot, as the motion session names its chain.
ROBOT_BODY = VKC_BODY


def disable_robot_pairs(world: World, body_name: str, robot) -> None:
    """Seed the world's allowed collisions with the robot file's disabled pairs (SRDF
    ``disable_collisions``) whose links are in body ``body_name``."""
    refs = set(world.body(body_name).link_refs.values())
    for a, b, reason in robot.disabled_collisions:
        ra, rb = LinkRef("robot", a), LinkRef("robot", b)
        if ra in refs and rb in refs:
            world.acm.disable(ra, rb, f"srdf {reason}".strip())


def _robot_world(robot, workdir: Path, options: WorldOptions, seed: int) -> World:
    """The session's world of the robot alone: its chain body loaded as the session loads it
    (:meth:`~vkc_up.motion.scene_bodies.SceneBodies.load_chain`), the same pairs allowed."""
    world = World(options)
    SceneBodies(world, workdir).load_chain(robot.vkc())
    disable_robot_pairs(world, ROBOT_BODY, robot)
    world.derive_acm(robot=ROBOT_BODY, rng=np.random.default_rng(seed))
    return world


def posture_collisions(robot, postures: Mapping[str, Mapping[str, float]], *, held: Mapping[str, float] | None = None,
                       options: WorldOptions | None = None, seed: int = 0) -> dict[str, list[Contact]]:
    """``{posture: colliding pairs}`` of the robot at each posture (group joint values over ``home``).

    Args:
        robot: a :class:`~vkc_up.robots.model.RobotDescription`.
        postures: named group configurations.
        held: values of held joints to use instead of the file's (the hand open or closed).
        options: the world's options (default: those of the motion session).
        seed: the allowed-collision derivation's seed (the session's default 0).
    """
    if held:
        robot = replace(robot, held={**robot.held, **dict(held)})
    with tempfile.TemporaryDirectory(prefix="vkc_selfcheck_") as tmp:
        world = _robot_world(robot, Path(tmp), options or WorldOptions(), seed)
    try:
        out = {}
        for name, q in postures.items():
            world.set_q(ROBOT_BODY, {**robot.home, **dict(q)})
            out[name] = sorted(world.contacts(), key=lambda c: c.distance)
        return out
    finally:
        world.close()
