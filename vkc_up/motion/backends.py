"""The motion back-ends by name: ``rrt`` (OMPL RRT-Connect and the closed-chain continuation) and
``trajopt`` (:mod:`vkc_up.motion.trajopt.backend`).

Apart from the trajopt package so that picking RRT-Connect does not import trajopt (its SQP solver
and SciPy's sparse matrices), which a run with RRT-Connect never uses.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from vkc_up.errors import MotionError

if TYPE_CHECKING:
    from vkc_up.motion.actions import ActionRunner, MotionOptions
    from vkc_up.motion.session import MotionSession
    from vkc_up.motion.trajopt.planner import TrajOptOptions

#: Names accepted by :func:`make_runner` (``--motion`` in a CLI).
MOTION_BACKENDS = ("rrt", "trajopt")


def make_runner(session: MotionSession, motion: str = "rrt", options: MotionOptions | None = None,
                seed: int = 0, trajopt: TrajOptOptions | None = None) -> ActionRunner:
    """An action runner with the named motion back-end.

    Args:
        session: the scene.
        motion: ``"rrt"`` (OMPL RRT-Connect + closed-chain continuation) or ``"trajopt"``.
        options: :class:`~vkc_up.motion.options.MotionOptions` (budget, IK, strictness) shared by
            both back-ends.
        seed: seed of the runner's ``numpy.random.default_rng``.
        trajopt: :class:`~vkc_up.motion.trajopt.planner.TrajOptOptions` for ``motion="trajopt"``.

    Raises:
        MotionError: unknown back-end name.
    """
    from vkc_up.motion.actions import ActionRunner

    if motion == "rrt":
        return ActionRunner(session, options, seed)
    if motion == "trajopt":
        from vkc_up.motion.trajopt.backend import TrajOptPlanner

        return ActionRunner(session, options, seed, planner=TrajOptPlanner(trajopt))
    raise MotionError(f"unknown motion back-end {motion!r} (choose from {', '.join(MOTION_BACKENDS)})")
