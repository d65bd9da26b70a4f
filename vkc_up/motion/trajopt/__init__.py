"""Optimisation-based motion planning on the VKC (paper Section IV-B, Eq. 2-4), TrajOpt-style.

Modules:

* :mod:`~vkc_up.motion.trajopt.problem` — the problem of Eq. 2-4 over q_1..q_T (objective matrices,
  bounds, the constraint-term interface: value + sparse Jacobian w.r.t. the stacked trajectory);
* :mod:`~vkc_up.motion.trajopt.goals` — per-state task functions: pose targets with free axes, joint
  targets, the closed-chain pose error;
* :mod:`~vkc_up.motion.trajopt.collision` — swept signed-distance constraint from PyBullet;
* :mod:`~vkc_up.motion.trajopt.bullet_model` — FK / Jacobians of the VKC body in the world;
* :mod:`~vkc_up.motion.trajopt.solver` — sequential convex programming, trust region, ℓ1 penalties,
  OSQP subproblems;
* :mod:`~vkc_up.motion.trajopt.init` — goal IK, A* base path, interpolation;
* :mod:`~vkc_up.motion.trajopt.planner` — :func:`plan_trajopt`: build, initialise, solve, verify.

PyBullet is imported by the modules that need it, not here, so the solver core can be used alone.
"""

from vkc_up.motion.trajopt.problem import (
    ConstraintTerm,
    LinearBounds,
    Linearization,
    StateFunction,
    StepTerm,
    TrajOptProblem,
    straight_line,
)
from vkc_up.motion.trajopt.solver import SQPOptions, TrajOptResult, solve_sqp

__all__ = [
    "ConstraintTerm",
    "LinearBounds",
    "Linearization",
    "SQPOptions",
    "StateFunction",
    "StepTerm",
    "TrajOptProblem",
    "TrajOptResult",
    "solve_sqp",
    "straight_line",
]
