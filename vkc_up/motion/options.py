"""Options of the action layer: one action (:class:`MotionOptions`) and a whole plan
(:class:`PlanExecutionOptions`).

Both are immutable in use: a caller that needs other values (a larger budget for a retry, no
strictness inside a plan) derives them with :func:`dataclasses.replace`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vkc_up.motion.articulated import ContinuationOptions
from vkc_up.motion.budget import MotionBudget
from vkc_up.motion.ik import IKOptions
from vkc_up.motion.plan_options import PlanExecutionOptions  # noqa: F401 - re-exported
from vkc_up.motion.rrt import RRTOptions


@dataclass(frozen=True)
class MotionOptions:
    """Options of the action instantiation.

    Attributes:
        budget: :class:`~vkc_up.motion.budget.MotionBudget`: the evaluations one attempt of one
            action may spend (IK + search; the default is about 10 s of work on a quiet 2-core
            machine, where the paper gave 5 min to the reach and 50 s to the opening), the
            attempts, their growth and the pick backtracks of a plan.
        ik: IK options (tolerances 1 mm / 0.01 rad; restarts).
        ik_solutions: verified IK goals collected per pose goal (RRT-Connect takes them all).
        limit_margin: IK goals whose arm joints come closer than this to a limit (rad) ...
        min_manipulability: ... or whose arm manipulability ``sqrt(det(J J^T))`` is below this are
            used only after the others (they make poor starts for the next action).
        quality_share: share of the IK budget spent looking for goals that pass both tests
            before any verified goal is accepted.
        ik_share: largest share of the action's budget the IK may use.
        base_seed_radius: whole-body IK seeds put the base within this distance of the target (m);
            None: the task robot's (:func:`vkc_up.robots.layout.seed_radius`).
        base_bounds_margin: the base's search box extends this far beyond start and goals (m).
        rrt: RRT-Connect options (its ``max_evaluations`` is replaced by what is left of the budget).
        continuation: closed-chain continuation options (its budget likewise).
        base_weight: IK motion cost of the base joints during continuation (arm joints cost 1):
            below 1 the base takes over more of the motion.
        lookahead: when a plan picks an articulated object's handle and the next action moves that
            object to a joint value, choose the pick goal from which that motion is feasible
            (:class:`~vkc_up.motion.lookahead.LookaheadPlanner`): the closed-chain path found is
            kept, re-verified on the attached chain, and used by the place; the place falls back
            to forward continuation if the check fails.
        lookahead_goals: grasp configurations at the goal value tried by the look-ahead.
        lookahead_share: largest share of the pick's budget the look-ahead may use.
        lookahead_screen: (perturbations, escapes) of the look-ahead's first, quick pass over its
            grasps near the pre-sampled base (the continuation's full numbers resume the grasps
            that got furthest).
        lookahead_reach: a grasp the look-ahead follows forward is kept only if RRT-Connect
            reaches it from the start within this many evaluations (0: not checked). A reachable grasp
            connects quickly, an unreachable one usually never does, so a short cap separates
            them cheaply; the backward grasps are checked together and kept either way.
            RRT-Connect's path from the check is the pick's path for the RRT back-end.
        guide_base: guide the closed-chain continuations of the look-ahead and of the place
            (:class:`~vkc_up.motion.articulated.ContinuationOptions` ``guide_path``) with the base
            driven towards closed-chain IK solutions near the task's pre-sampled base poses or
            through coarse closed-chain IK solutions every 0.25
            (:func:`~vkc_up.motion.kinds.closed_chain.coarse_guide`). Without a guide the
            least-norm continuation moves the base only once the arm is stretched, which is too
            late to take the base into a doorway.
        strict: raise MotionError on a planning failure instead of returning it.
    """

    budget: MotionBudget = field(default_factory=MotionBudget)
    ik: IKOptions = field(default_factory=lambda: IKOptions(restarts=300))
    ik_solutions: int = 2
    ik_share: float = 0.3
    limit_margin: float = 0.3
    min_manipulability: float = 0.02
    quality_share: float = 0.2
    base_seed_radius: float | None = None
    base_bounds_margin: float = 1.5
    rrt: RRTOptions = field(default_factory=lambda: RRTOptions(range=1.0))
    continuation: ContinuationOptions = field(default_factory=ContinuationOptions)
    base_weight: float = 0.5
    lookahead: bool = True
    lookahead_goals: int = 3
    lookahead_share: float = 0.6
    lookahead_screen: tuple[int, int] = (3, 1)
    lookahead_reach: int = 6_000
    guide_base: bool = True
    strict: bool = True
