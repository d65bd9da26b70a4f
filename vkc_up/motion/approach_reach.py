"""How far the arm reaches while holding one approach: continuation outward from reach samples.

The reach samples (:class:`~vkc_up.robots.reach.ReachSamples`) matching a target's approach within
a cone of some degrees bound the reach with that approach only loosely: a tool tilted outward by
the cone's angle reaches several centimetres further than the exact approach, and whether a base
beside a table can reach a point on it is decided by those centimetres. :func:`approach_reach`
takes the farthest matching samples and, with the base where the sample stands and the arm alone
(collisions ignored: they only shorten the reach), moves the target outward along the base-target
line in steps, each IK seeded with the previous step's solution, holding the target's exact
orientation and height. The farthest solved distance, over the samples tried, is the reach with
that approach; it is cached per robot, height and approach (the vertical seen from the tool), so a
scene asks once per table height.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

#: matching samples (the farthest first) the continuation starts from.
START_SAMPLES = 2
#: continuation step (m) and its first offset from the sample's own distance (m; inward first:
#: a sample tilted within the cone may not hold the exact approach at its own distance).
STEP = 0.04
FIRST_OFFSET = -0.08
#: halvings of the step once a step fails (the reach is found to ``STEP / 2**HALVINGS``).
HALVINGS = 3
#: DLS iterations of the first solve (from the sample) and of each step (from the last solution).
FIRST_ITERS = 120
STEP_ITERS = 20

_CACHE: dict[tuple, float | None] = {}


def approach_reach(session, tcp: np.ndarray, target_tcp: np.ndarray, tcp_rot: np.ndarray,
                   bases: np.ndarray, arms: np.ndarray, arm_names: Sequence[str],
                   r: np.ndarray) -> float | None:
    """The largest horizontal TCP distance from the base axis at which the arm holds the TCP
    orientation ``tcp_rot`` at ``target_tcp``'s height (None when no sample's continuation
    solved at all).

    Args:
        session: the :class:`~vkc_up.motion.session.MotionSession` (its robot body is moved and
            restored).
        tcp: 4x4 TCP pose in the end-effector link.
        target_tcp: the target TCP position (world).
        tcp_rot: the target TCP orientation (3 x 3, world).
        bases, arms, r: the matching samples (:meth:`~vkc_up.robots.reach.ReachSamples.matching`).
        arm_names: the columns of ``arms``.
    """
    key = (session.task.robot.model, round(float(target_tcp[2]), 2), tuple(np.round(tcp_rot[2], 2)))
    if key not in _CACHE:
        best = None
        for i in np.argsort(-r)[:START_SAMPLES]:
            got = _continue_outward(session, tcp, target_tcp, tcp_rot, bases[i], arms[i], arm_names)
            if got is not None and (best is None or got > best):
                best = got
        _CACHE[key] = best
    return _CACHE[key]


def _continue_outward(session, tcp, target_tcp, tcp_rot, base, arm, arm_names) -> float | None:
    """The farthest distance the arm holds the approach from one sample's base (see the module
    docstring): solved first :data:`FIRST_OFFSET` inside the sample's own distance, then outward by
    :data:`STEP` while it solves, the last step halved :data:`HALVINGS` times; None if the first
    solve fails."""
    from vkc_up.motion.ik import IKOptions

    w, b = session.world, session.body
    saved = w.get_q(b)
    d0 = float(np.hypot(*(target_tcp[:2] - base[:2])))
    u = (target_tcp[:2] - base[:2]) / max(d0, 1e-9)
    try:
        w.set_q(b, dict(zip(session.base_joints, map(float, base))))
        q = _solve_at(session, tcp, target_tcp, tcp_rot, u, FIRST_OFFSET, dict(zip(arm_names, map(float, arm))),
                      IKOptions(restarts=0, check_collision=False, max_iters=FIRST_ITERS))
        if q is None:
            return None
        best, step, halvings = FIRST_OFFSET, STEP, 0
        step_opt = IKOptions(restarts=0, check_collision=False, max_iters=STEP_ITERS)
        while halvings <= HALVINGS:
            sol = _solve_at(session, tcp, target_tcp, tcp_rot, u, best + step, q, step_opt)
            if sol is not None:
                best, q = best + step, sol
            else:
                halvings += 1
                step /= 2
    finally:
        w.set_q(b, saved)
    return d0 + best


def _solve_at(session, tcp, target_tcp, tcp_rot, u, offset, seed, options) -> dict[str, float] | None:
    """The arm's solution with the TCP ``offset`` beyond the target along ``u``, or None."""
    from vkc_up.kinematics import se3
    from vkc_up.motion.ik import IKTarget, solve_ik

    T = np.eye(4)
    T[:3, :3] = tcp_rot
    T[:3, 3] = [target_tcp[0] + offset * u[0], target_tcp[1] + offset * u[1], target_tcp[2]]
    xyz, quat = se3.matrix_to_pose(T @ se3.inverse(tcp))
    res = solve_ik(session.world, session.body, session.arm_joints, IKTarget(session.ee_link, xyz, quat),
                   rng=np.random.default_rng(0), seed=seed, options=options)
    return res.q if res.success else None
