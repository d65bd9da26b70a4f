"""Verified IK goals for an action's target: good ones (away from limits and singularities)
first, each group cheapest first (L1 from the current configuration).

With base joints among the joints, no acceptance test and a task that gives no base poses (a
user's scene), the random seeds come from a :class:`~vkc_up.motion.base_seeds.BaseSeeder` (bases
where the arm reaches the target, outside the obstacles, whole posture collision-free) within the
seed box, and the base is kept out of the obstacles' footprints while iterating; the search for
well-posed goals takes the seeder's reach-sample postures only (:meth:`BaseSeeder.restart
<vkc_up.motion.base_seeds.BaseSeeder.restart>`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from vkc_up.motion.base_seeds import gives_base_poses, make_seeder
from vkc_up.motion.budget import MIN_SEARCH, Start
from vkc_up.motion.ik import IKTarget, Jacobian, solve_ik
from vkc_up.motion.results import IKReport, SeedReport

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.kinds.context import ActionContext


@dataclass(frozen=True)
class IKQuery:
    """What an IK search solved for: the pose ``target`` over ``joints``. A path planned to the
    search's goals may keep that pose as its goal instead (an optimising strategy: Eq. 4)."""

    joints: tuple[str, ...]
    target: IKTarget


@dataclass
class IKGoals:
    """The goals one IK search found for a target.

    Attributes:
        goals: verified configurations over the searched joints, best first.
        reason: why there are none, in one line ("" when there are some): the IK's own reason,
            which names the colliding pairs and how close it got.
        time_s: wall time of the search.
        ik: the IK's :class:`~vkc_up.motion.results.IKReport` (None if no seed was tried).
        seeding: the base seeder's :class:`~vkc_up.motion.results.SeedReport` (None without one).
        query: the :class:`IKQuery` the goals were solved for (None: goals given, not searched).
    """

    goals: list[dict[str, float]]
    reason: str = ""
    time_s: float = 0.0
    ik: IKReport | None = None
    seeding: SeedReport | None = None
    query: IKQuery | None = None

    def __bool__(self) -> bool:
        return bool(self.goals)


def search_goals(ctx: ActionContext, joints: Sequence[str], target: IKTarget, t0: Start, *,
                 seed_bounds: Mapping[str, tuple[float, float]] | None = None,
                 accept=None, budget: int | None = None, quality: bool = True,
                 n_solutions: int | None = None) -> IKGoals:
    """Verified IK goals for ``target`` over ``joints`` (see the module docstring).

    Args:
        ctx: the action's context (session, options, rng).
        t0: the action's start (the IK spends at most 60 % of what is left of its budget).
        seed_bounds: the IK's seed box.
        accept: a further test a goal must pass (the conventional base sampling's arm check).
        budget: the IK's evaluations (default: ``ik_share`` of the action's budget).
        quality: spend ``quality_share`` of them on goals that pass both quality tests first.
        n_solutions: goals to collect (default ``options.ik_solutions``).
    """
    opt = ctx.options
    query = IKQuery(tuple(joints), target)
    n = opt.ik_solutions if n_solutions is None else n_solutions
    total = max(MIN_SEARCH, int(min(opt.budget.evaluations * opt.ik_share if budget is None else budget,
                                    0.6 * ctx.left(t0))))
    s = ctx.session
    cur = s.world.get_q(s.body, joints)
    seeder = None
    base = any(j in joints for j in s.base_joints)
    # An acceptance test asks more of a base than reaching (the arm alone must follow a handle
    # from it: the conventional encoding's base sampling), so its seeds keep the whole box; so
    # do tasks laid out with base poses, whose results compare with the authors' box seeding.
    if base and accept is None and not gives_base_poses(s.task):
        t_seed = time.perf_counter()
        seeder, why = make_seeder(s, joints, target, ctx.rng, seed_bounds)
        if why:
            return IKGoals([], why, time.perf_counter() - t_seed,
                           seeding=seeder.stats.report() if seeder is not None else None, query=query)

    def good_quality(q) -> bool:
        m, w = candidate_quality(ctx, q, target.link)
        return m >= opt.limit_margin and w >= opt.min_manipulability

    def solve(evaluations: float, test):
        return solve_ik(s.world, s.body, joints, target, rng=ctx.rng, seed_bounds=seed_bounds,
                        options=replace(opt.ik, max_evaluations=int(evaluations)), accept=test,
                        n_solutions=n, seed_sampler=seeder,
                        seed_filter=(lambda q: _free_base_seed(ctx, q)) if base and seeder is None
                        else None,
                        seed_slack=seeder.slack if seeder is not None else None,
                        project=seeder.projection(joints) if seeder is not None else None)

    t_start = Start.now(s.world.meter)
    r = None
    if quality and opt.quality_share > 0:
        if seeder is not None:
            seeder.restart(ring=False)
        r = solve(total * opt.quality_share,
                  lambda q: good_quality(q) and (accept is None or accept(q)))
    if r is None or not r.success:  # fall back to goals near limits / singularities
        if seeder is not None:
            seeder.restart()
        r = solve(max(MIN_SEARCH, total - t_start.spent()), accept)
    r.time_s = t_start.seconds()
    seeding = seeder.stats.report() if seeder else None
    if not r.success:
        return IKGoals([], r.reason, r.time_s, r.report, seeding, query)
    flags = [good_quality(q) for q in r.candidates]
    good = [q for q, f in zip(r.candidates, flags) if f]
    rest = [q for q, f in zip(r.candidates, flags) if not f]

    def l1(q):
        return sum(abs(q[j] - cur[j]) for j in joints)

    return IKGoals(sorted(good, key=l1) + sorted(rest, key=l1), "", r.time_s, r.report, seeding, query)


def _free_base_seed(ctx: ActionContext, q: Mapping[str, float]) -> bool:
    """A box seed is kept if the robot, at the seed's base and its current arm configuration,
    is collision-free (base seeds inside tables are redrawn)."""
    s = ctx.session
    b = s.body
    saved = s.world.get_q(b, s.base_joints)
    try:
        s.world.set_q(b, {n: q[n] for n in s.base_joints if n in q})
        return not s.world.in_collision()
    finally:
        s.world.set_q(b, saved)


def candidate_quality(ctx: ActionContext, q: Mapping[str, float], link: str) -> tuple[float, float]:
    """(smallest arm-joint distance to a limit, arm manipulability sqrt(det(J J^T))) at ``q``."""
    s = ctx.session
    b = s.body
    saved = s.world.get_q(b)
    try:
        s.world.set_q(b, q)
        margin = min(min(v - b.limits[n][0], b.limits[n][1] - v)
                     for n, v in ((n, s.world.get_q(b, [n])[n]) for n in s.arm_joints))
        j = Jacobian(s.world, b, b.link_index[link], s.arm_joints)()
        w = float(np.sqrt(max(np.linalg.det(j @ j.T), 0.0)))
    finally:
        s.world.set_q(b, saved)
    return margin, w
