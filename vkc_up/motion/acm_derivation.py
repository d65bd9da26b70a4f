"""The allowed-collision rules of a :class:`~vkc_up.motion.world.World`, derived from its bodies.

What the kinematics says must touch (:func:`add_kinematic_pairs`), what the robot touches in every
sampled configuration (always-colliding pairs) and what the static scene touches at its start
(tolerated as deep as now): :func:`derive_acm` does all three once per scene; the kinematic pairs are
recomputed whenever a chain changes (:func:`rebuild_kinematic_pairs`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pybullet as pb

from vkc_up.kinematics import adjacency
from vkc_up.motion.acm import LinkRef
from vkc_up.motion.bodies import Body

if TYPE_CHECKING:
    from vkc_up.motion.world import World


def derive_acm(world: "World", robot: str | None = None, rng: np.random.Generator | None = None) -> None:
    """See :meth:`World.derive_acm <vkc_up.motion.world.World.derive_acm>`."""
    for b in world.bodies.values():
        _disable_kinematic_pairs(world, b)
    world.refresh()  # the robot's samples below see Bullet's contacts: those pairs filtered first
    if robot is not None:
        _always_colliding(world, world.body(robot), rng or np.random.default_rng(0))
    others = [b for n, b in world.bodies.items() if n != robot]
    opt = world.options
    tol = opt.touch_tolerance
    for ba in others:  # links of one object touching each other at the start
        for cp in pb.getClosestPoints(ba.uid, ba.uid, opt.contact_threshold, physicsClientId=world.cid):
            ra, rb = ba.link_refs[cp[3]], ba.link_refs[cp[4]]
            if cp[8] < opt.margin and not world.acm.is_disabled(ra, rb):
                world.acm.tolerate(ra, rb, cp[8] - tol)
    for i, ba in enumerate(others):
        for bb in others[i + 1:]:
            for cp in pb.getClosestPoints(ba.uid, bb.uid, opt.contact_threshold, physicsClientId=world.cid):
                ra, rb = ba.link_refs[cp[3]], bb.link_refs[cp[4]]
                if cp[8] < opt.margin:
                    world.acm.tolerate(ra, rb, cp[8] - tol)
    world.refresh()


def add_kinematic_pairs(world: "World", b: Body) -> None:
    """See :meth:`World.add_kinematic_pairs <vkc_up.motion.world.World.add_kinematic_pairs>`."""
    _disable_kinematic_pairs(world, b)
    world.refresh()


def rebuild_kinematic_pairs(world: "World") -> None:
    """Recompute the ``rigid`` and ``adjacent`` pairs of every body (after a chain changed); Bullet's
    filter is brought up to date once, at the end."""
    world.acm.remove_reason(adjacency.RIGID)
    world.acm.remove_reason(adjacency.ADJACENT)
    for b in world.bodies.values():
        _disable_kinematic_pairs(world, b)
    world.refresh()


def _disable_kinematic_pairs(world: "World", b: Body) -> None:
    for la, lb, reason in adjacency.kinematic_pairs(b.tree_joints(), sorted(b.link_refs)):
        world.acm.disable(b.link_refs[la], b.link_refs[lb], reason)


def _always_colliding(world: "World", b: Body, rng: np.random.Generator) -> None:
    """Disable the pairs of ``b`` in contact in every one of ``always_collision_samples`` random
    configurations (joint values restored afterwards)."""
    n = world.options.always_collision_samples
    if n <= 0 or not b.joints:
        return
    saved = world.get_q(b)
    names = list(b.joints)
    lo = np.array([max(b.limits[k][0], -math.pi) for k in names])
    hi = np.array([min(b.limits[k][1], math.pi) for k in names])
    counts: dict[tuple[LinkRef, LinkRef], int] = {}
    for _ in range(n):
        world.set_q_array(b, names, rng.uniform(lo, hi))
        pb.performCollisionDetection(physicsClientId=world.cid)
        seen = set()
        for cp in pb.getContactPoints(bodyA=b.uid, bodyB=b.uid, physicsClientId=world.cid):
            if cp[8] < world.options.margin:
                ra, rb = b.link_refs[cp[3]], b.link_refs[cp[4]]
                seen.add((ra, rb) if ra <= rb else (rb, ra))
        for k in seen:
            counts[k] = counts.get(k, 0) + 1
    for (ra, rb), cnt in counts.items():
        if cnt == n:
            world.acm.disable(ra, rb, "always")
    world.set_q(b, saved)


def tolerate_joint_sweep(world: "World", name: str, joint: str, skip: tuple[str, ...] = (),
                         steps: int = 60) -> None:
    """Tolerate the contacts body ``name`` makes with the static scene when it moves *alone* along
    ``joint`` (bodies in ``skip``, the robot, are not the static scene).

    The task says the object moves along its joint; where its model rubs the surrounding static
    geometry on the way (a door's hinge edge against the wall it is set in), that is a property
    of the models, not something the robot can avoid. Such pairs get a tolerance equal to the
    deepest penetration seen in the sweep (minus ``touch_tolerance``), never more.
    """
    body = world.body(name)
    lo, hi = body.limits[joint]
    saved = world.get_q(body)
    others = [b for n, b in world.bodies.items() if n not in (*skip, name)]
    worst: dict[tuple[LinkRef, LinkRef], float] = {}
    moving = {i for i in body.link_refs if i != -1 and i not in body.rigid_group(-1)}
    try:
        for v in np.linspace(lo, hi, steps):
            world.set_q(body, {joint: float(v)})
            for ob in others:
                for cp in pb.getClosestPoints(body.uid, ob.uid, 0.0, physicsClientId=world.cid):
                    if cp[3] not in moving or cp[8] >= world.options.margin:
                        continue
                    k = (body.link_refs[cp[3]], ob.link_refs[cp[4]])
                    worst[k] = min(worst.get(k, 0.0), cp[8])
    finally:
        world.set_q(body, saved)
    for (a, b), d in worst.items():
        world.acm.tolerate(a, b, d - world.options.touch_tolerance)
