"""RRT-Connect from OMPL (the ``ompl`` 2.x nanobind package) in a chain's joint space.

The planner works on a :class:`~vkc_up.motion.world.World` body and a list of joint names. States are
checked by :meth:`World.in_collision` (a plain Python callable given to OMPL) and motions by a
Python :class:`ompl.base.MotionValidator` subclass that calls :meth:`World.check_motion`, i.e. a
continuous check whose step is bounded in the *workspace* (no point moves more than
``WorldOptions.motion_resolution`` between checked states), not a fraction of the joint-space extent.
After solving, OMPL's ``PathSimplifier`` shortens the path (its shortcuts are validated by the same
motion validator) and the path is resampled to a fixed joint-space resolution.

Randomness: OMPL samples with its own generator. Each call re-seeds OMPL's seed generator with an
integer drawn from the ``numpy.random.Generator`` passed in, so a run is repeatable for a given seed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.results import FailureCause
from vkc_up.motion.world import Body, World, interpolate_path

_OMPL = None


def _ompl():
    global _OMPL
    if _OMPL is None:
        from ompl import base as ob, geometric as og, util as ou

        ou.setLogLevel(ou.LOG_NONE)
        _OMPL = (ob, og, ou)
    return _OMPL


@dataclass
class RRTOptions:
    """Options of :func:`plan_rrt_connect`.

    Attributes:
        max_evaluations: the search's budget in evaluations (state and motion checks, counted by
            the world's :class:`~vkc_up.motion.budget.WorkMeter`): OMPL's termination condition
            reads that count, not a clock, so a seeded search finds the same path at any load.
        range: RRT-Connect's extension length in joint space (0 = OMPL's default, 20 % of the extent).
        simplify: shorten the path with OMPL's PathSimplifier.
        simplify_evaluations: evaluations for OMPL's full ``simplify`` after vertex reduction
            (0 = only ``reduceVertices`` and ``collapseCloseVertices``, which are bounded and cheap).
        resolution: largest change of any joint between rows of the returned path (rad or m).
        search_resolution: workspace resolution (m) of the motion checks during search and
            simplification (None = the world's ``motion_resolution``). The returned path is always
            re-validated at the world's (finer) resolution; a path that fails there is discarded and
            the search repeated at the fine resolution.
        attempts: independent searches within the budget (a fresh tree each time); a search
            that finds nothing in its share of the budget is restarted, which helps with narrow
            passages more than one long search.
        max_checks: also end each search after this many state-validity checks (None: the
            evaluation budget alone).
    """

    max_evaluations: int = 60_000
    range: float = 0.0
    search_resolution: float | None = 0.03
    attempts: int = 3
    max_checks: int | None = None
    simplify: bool = True
    simplify_evaluations: int = 0
    resolution: float = 0.05


@dataclass
class PathResult:
    """A joint-space path or the reason there is none.

    Attributes:
        success: a collision-free path was found.
        joint_names: the path's columns.
        path: (N, dof) array, row 0 = start, last row = goal (None on failure).
        reason: why planning failed ("" on success).
        time_s: wall time of search + simplification.
        plan_time_s: wall time of the search alone.
        states_checked: number of state validity checks.
        goal_index: which of the goals the path ends at.
        cause: why it failed (:class:`~vkc_up.motion.results.FailureCause`; None on success).
    """

    success: bool
    joint_names: list[str]
    path: np.ndarray | None = None
    reason: str = ""
    time_s: float = 0.0
    plan_time_s: float = 0.0
    states_checked: int = 0
    goal_index: int = 0
    extra: dict = field(default_factory=dict)
    cause: FailureCause | None = None


def _make_validator(ob, world: World, body: Body, names: Sequence[str], si, resolution: float):
    class _Continuous(ob.MotionValidator):
        """OMPL motion validator calling the world's workspace-resolution continuous check."""

        def __init__(self, si_):
            super().__init__(si_)

        def checkMotion(self, a, b):  # noqa: N802 - OMPL's name
            n = len(names)
            qa = np.array([a[i] for i in range(n)])
            qb = np.array([b[i] for i in range(n)])
            return world.check_motion(body, names, qa, qb, resolution)

    return _Continuous(si)


def _search(ob, og, ou, world: World, b: Body, names: list[str], lo: np.ndarray, hi: np.ndarray,
            qs: np.ndarray, qgs: list[np.ndarray], rng: np.random.Generator, opt: RRTOptions,
            budget: int, resolution: float):
    """One RRT-Connect search + simplification; returns (rows or None, status, states checked)."""
    ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
    n_dof = len(names)
    space = ob.RealVectorStateSpace(n_dof)
    rb = ob.RealVectorBounds(n_dof)
    for i in range(n_dof):
        rb.setLow(i, float(lo[i]))
        rb.setHigh(i, float(hi[i] if hi[i] > lo[i] else lo[i] + 1e-6))
    space.setBounds(rb)
    si = ob.SpaceInformation(space)
    counter = [0]

    def valid(state) -> bool:
        counter[0] += 1
        world.set_q_array(b, names, [state[i] for i in range(n_dof)])
        return not world.in_collision()

    si.setStateValidityChecker(valid)
    mv = _make_validator(ob, world, b, names, si, resolution)
    si.setMotionValidator(mv)
    si.setup()
    s = si.allocState()
    for i in range(n_dof):
        s[i] = float(qs[i])
    pdef = ob.ProblemDefinition(si)
    pdef.addStartState(s)
    goal = ob.GoalStates(si)
    for qg in qgs:
        g = si.allocState()
        for i in range(n_dof):
            g[i] = float(qg[i])
        goal.addState(g)
    pdef.setGoal(goal)
    planner = og.RRTConnect(si)
    if opt.range > 0:
        planner.setRange(opt.range)
    planner.setProblemDefinition(pdef)
    planner.setup()
    meter = world.meter
    mark = meter.count
    cap = opt.max_checks or math.inf
    status = planner.solve(ob.PlannerTerminationCondition(
        lambda: meter.count - mark >= budget or counter[0] >= cap))
    if not pdef.hasExactSolution():
        return None, status.asString(), counter[0]
    path = pdef.getSolutionPath()
    if opt.simplify:
        ps = og.PathSimplifier(si)
        ps.reduceVertices(path)
        ps.collapseCloseVertices(path)
        if opt.simplify_evaluations > 0:
            end = meter.count + opt.simplify_evaluations
            ps.simplify(path, ob.PlannerTerminationCondition(lambda: meter.count >= end))
    rows = np.array([[st[i] for i in range(n_dof)] for st in path.getStates()])
    gi = int(np.argmin([np.max(np.abs(rows[-1] - q)) for q in qgs]))
    rows[0], rows[-1] = qs, qgs[gi]
    return rows, status.asString(), counter[0]


def plan_rrt_connect(world: World, body: Body | str, joint_names: Sequence[str],
                     start: Mapping[str, float],
                     goal: Mapping[str, float] | Sequence[Mapping[str, float]], *,
                     rng: np.random.Generator, bounds: Mapping[str, tuple[float, float]] | None = None,
                     options: RRTOptions | None = None) -> PathResult:
    """Plan a collision-free joint path from ``start`` to ``goal`` with OMPL's RRT-Connect.

    Joints of the body outside ``joint_names`` stay at their current values. The world's joint values
    are restored before returning.

    Args:
        world: the world.
        body: body (or name) whose joints are planned.
        joint_names: the planned joints (the chain ``r`` of the action).
        start: start values (every planned joint).
        goal: goal values (every planned joint), or a list of alternative goals (e.g. several IK
            solutions): RRT-Connect grows its goal tree from all of them and returns a path to the
            first it connects to (``result.goal_index`` says which).
        rng: generator from which OMPL's seed is drawn.
        bounds: per-joint sampling bounds (default: the joint limits; revolute clipped to [-pi, pi]).
            Use it to keep a mobile base's x, y search near the start and the goal.
        options: :class:`RRTOptions`.

    Returns:
        PathResult; on failure ``reason`` says "start in collision (...)", "goal in collision (...)",
        "start/goal outside the bounds" or "no path within N evaluations".
    """
    _ompl()  # OMPL missing is an error before any work
    opt = options or RRTOptions()
    t0 = time.perf_counter()
    b = body if isinstance(body, Body) else world.body(body)
    names = list(joint_names)
    for n in names:
        if n not in b.joints:
            raise MotionError(f"rrt: body {b.name!r} has no movable joint {n!r}")
    goals = [goal] if isinstance(goal, Mapping) else list(goal)
    if not goals:
        raise MotionError("rrt: no goal given")
    for n in names:
        if n not in start or any(n not in g for g in goals):
            raise MotionError(f"rrt: start or goal lacks a value for joint {n!r}")
    qs = np.array([start[n] for n in names], float)
    qgs = [np.array([g[n] for n in names], float) for g in goals]
    saved = world.get_q(b)
    res = PathResult(False, names)
    try:
        res.reason, free_goals = _endpoint_problem(world, b, names, qs, qgs)
        if res.reason:
            res.cause = FailureCause.START_IN_COLLISION if res.reason.startswith("start") else \
                FailureCause.GOAL_IN_COLLISION
            return res
        lo, hi = _sampling_box(b, names, qs, qgs, bounds)
        lim_lo = np.array([b.limits[n][0] for n in names])
        lim_hi = np.array([b.limits[n][1] for n in names])
        if np.any(qs < lim_lo - 1e-9) or np.any(qs > lim_hi + 1e-9) or \
                any(np.any(qg < lim_lo - 1e-9) or np.any(qg > lim_hi + 1e-9) for qg in qgs):
            res.reason = "start/goal outside the joint limits"
            res.cause = FailureCause.BAD_INPUT
            return res
        for i in free_goals:
            if world.check_motion(b, names, qs, qgs[i]):
                res.success = True
                res.path = interpolate_path(np.vstack([qs, qgs[i]]), opt.resolution)
                res.plan_time_s = time.perf_counter() - t0
                res.time_s = res.plan_time_s
                res.extra["direct"] = True
                res.goal_index = i
                return res
        _search_attempts(world, b, names, lo, hi, qs, qgs, free_goals, rng, opt, t0, res)
        return res
    finally:
        world.set_q(b, saved)


def _endpoint_problem(world: World, b: Body, names: list[str], qs: np.ndarray,
                      qgs: list[np.ndarray]) -> tuple[str, list[int]]:
    """("start in collision ..." / "goal in collision ..." or "", indices of the free goals)."""
    world.set_q_array(b, names, qs)
    cs = world.contacts(first=True)
    if cs:
        return f"start in collision ({cs[0]})", []
    free_goals = []
    first_contact = None
    for i, qg in enumerate(qgs):
        world.set_q_array(b, names, qg)
        cs = world.contacts(first=True)
        if cs:
            first_contact = first_contact or cs[0]
        else:
            free_goals.append(i)
    if not free_goals:
        return f"goal in collision ({first_contact})", []
    return "", free_goals


def _sampling_box(b: Body, names: list[str], qs: np.ndarray, qgs: list[np.ndarray],
                  bounds: Mapping[str, tuple[float, float]] | None) -> tuple[np.ndarray, np.ndarray]:
    """The search's box: the limits (revolute ones clipped to [-pi, pi]) narrowed by ``bounds``,
    widened to contain the start and every goal."""
    lo = np.empty(len(names))
    hi = np.empty(len(names))
    for i, n in enumerate(names):
        lw, hg = b.limits[n]
        if b.joint_type[n] == "revolute":
            lw, hg = max(lw, -math.pi), min(hg, math.pi)
        if bounds and n in bounds:
            lw, hg = max(lw, bounds[n][0]), min(hg, bounds[n][1])
        lo[i], hi[i] = min(lw, qs[i]), max(hg, qs[i])
    for qg in qgs:
        lo, hi = np.minimum(lo, qg), np.maximum(hi, qg)
    return lo, hi


def _search_attempts(world: World, b: Body, names: list[str], lo: np.ndarray, hi: np.ndarray,
                     qs: np.ndarray, qgs: list[np.ndarray], free_goals: list[int],
                     rng: np.random.Generator, opt: RRTOptions, t0: float, res: PathResult) -> None:
    """Up to ``opt.attempts`` searches sharing what is left of the budget, the coarse motion
    resolution first and the world's fine one for the last (or after a path failed the fine
    re-validation); fills ``res``."""
    ob, og, ou = _ompl()
    free_qgs = [qgs[i] for i in free_goals]
    meter = world.meter
    end = meter.count + opt.max_evaluations
    fine = world.options.motion_resolution
    coarse = opt.search_resolution or fine
    tries = max(1, opt.attempts)
    total_checked = 0
    last_status = ""
    for attempt in range(tries):
        left = end - meter.count
        if left <= 0:
            break
        share = max(1, left // (tries - attempt))
        res_k = coarse if attempt < tries - 1 or coarse == fine else fine
        rows, status, checked = _search(ob, og, ou, world, b, names, lo, hi, qs, free_qgs, rng,
                                        opt, share, res_k)
        total_checked += checked
        last_status = status
        if rows is None:
            continue
        if res_k != fine and not all(world.check_motion(b, names, rows[i], rows[i + 1])
                                     for i in range(len(rows) - 1)):
            res.extra["fine_validation_failures"] = res.extra.get("fine_validation_failures", 0) + 1
            coarse = fine
            continue
        res.path = interpolate_path(rows, opt.resolution)
        res.success = True
        res.extra["attempt"] = attempt + 1
        gi = int(np.argmin([np.max(np.abs(rows[-1] - q)) for q in free_qgs]))
        res.goal_index = free_goals[gi]
        break
    res.states_checked = total_checked
    res.plan_time_s = time.perf_counter() - t0
    res.time_s = res.plan_time_s
    if not res.success:
        res.cause = FailureCause.PATH_NOT_FOUND
        res.reason = (f"no path within {opt.max_evaluations} evaluations "
                      f"(RRT-Connect: {last_status or 'not run'}, {total_checked} states checked)")
