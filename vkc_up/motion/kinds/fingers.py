"""The fingers close on what the hand grasps and open to let it go: the hand's gripper joints
(:class:`~vkc_up.robots.model.Hand`, movable joints of the chain outside the planning group) as
stages of a pick and a place (:mod:`~vkc_up.motion.kinds.grasp_stages`).

Closing is not a blind move to the closed values: each gripper joint moves from where it is towards
its closed value, the others held, until a link it moves (a finger) touches anything, with the grasp
allowance lifted (the object counts as an obstacle), and stops at the last value that does not (at
most the bisection's last step, well under :data:`CONTACT_TOL`, short of the surface: a held tool
that the fingers pressed into would collide with them once the allowance moves to what the tool
picks, the arena's cube): a scan of :data:`SCAN` steps finds the first touching value, then
:data:`BISECT` halvings of the step before it the contact value (a joint that meets nothing closes
fully). When the joints' stopping values together touch (two fingers meeting each other), all of
them back off together by the same halvings. Every check is a counted collision query, so the seed
decides the values as it decides the rest of a run.

A robot whose hand has no gripper joint (``husky_ur5e``'s fixed fingers, or no hand described) has
no finger stages.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from vkc_up.robots.hand import links_moved_by

#: How far (m) short of the surface a closed finger may stop (the bisection ends far closer).
CONTACT_TOL = 1e-3
#: Coarse steps from open to closed, then halvings of the step that first touches.
SCAN, BISECT = 10, 10
#: Rows of a finger motion (straight in joint space): the animation shows it, the timing times it.
ROWS = 6


def finger_joints(session) -> list[str]:
    """The hand's gripper joints in the chain (none when the hand has none)."""
    return [n for n in session.robot.hand_joints if n in session.vkc.joint_names]


def _touching(session, q: Mapping[str, float], fingers) -> bool:
    w, b = session.world, session.body
    w.set_q(b, dict(q))
    return any(c.a in fingers or c.b in fingers for c in w.contacts(margin=0.0))


def _fingers(session, joints) -> set:
    """The chain's links (LinkRefs) the gripper ``joints`` move."""
    b = session.body
    names = links_moved_by(session.robot.tree, tuple(joints))
    return {b.link_refs[b.link_index[n]] for n in names if n in b.link_index}


def _stop(touching, lo: float, hi: float) -> float:
    """The furthest fraction in [lo, hi] of a closing that does not touch (lo does not)."""
    for _ in range(BISECT):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if touching(mid) else (mid, hi)
    return lo


def _closing_fraction(touching) -> float:
    """How far (0..1) a closing ``touching(t)`` goes before it touches: the scan, then the bisection."""
    if touching(0.0):
        return 0.0
    prev = 0.0
    for k in range(1, SCAN + 1):
        t = k / SCAN
        if touching(t):
            return _stop(touching, prev, t)
        prev = t
    return 1.0


def closing_values(session) -> dict[str, float]:
    """The gripper joint values at which the fingers, closing from where they are, first reach what
    lies between them (see the module docstring); the world is left as it was."""
    hand = session.robot.hand
    joints = finger_joints(session)
    w, b = session.world, session.body
    saved_q, saved_acm = w.get_q(b), w.acm.copy()
    w.acm.remove_reason("grasp")  # the object is what the fingers must stop at
    w.refresh()
    start = {n: saved_q[n] for n in joints}
    try:
        out = {}
        for n in joints:
            span = hand.closed[n] - start[n]
            links = _fingers(session, (n,))
            f = _closing_fraction(lambda t, n=n, span=span, links=links: _touching(
                session, {**saved_q, n: start[n] + t * span}, links))
            out[n] = start[n] + f * span

        every = _fingers(session, joints)

        def together(t: float) -> bool:
            return _touching(session, {**saved_q, **{n: start[n] + t * (out[n] - start[n]) for n in joints}}, every)

        if joints and together(1.0):
            f = _stop(together, 0.0, 1.0)
            out = {n: start[n] + f * (out[n] - start[n]) for n in joints}
        return out
    finally:
        w.acm = saved_acm
        w.refresh()
        w.set_q(b, saved_q)


def finger_rows(session, goal: Mapping[str, float]) -> np.ndarray:
    """:data:`ROWS` rows over :func:`finger_joints` from their current values to ``goal``."""
    joints = finger_joints(session)
    q = session.vkc.q
    a = np.array([q[n] for n in joints])
    z = np.array([goal[n] for n in joints])
    return np.array([a + (z - a) * k / (ROWS - 1) for k in range(ROWS)])
