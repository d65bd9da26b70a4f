"""Trajopt motion planning on a VKC body: build Eq. 2-4, initialise, solve, verify independently.

:func:`plan_trajopt` is the entry point the action instantiation calls for ``motion="trajopt"``. It

1. poses the problem of Eq. 2-4 (:class:`~vkc_up.motion.trajopt.problem.TrajOptProblem`): the goal
   (:class:`PoseGoal` and/or :class:`JointGoal`) at q_T, closed-chain holds (:class:`LinkHold`: an
   articulated object's base link kept at its world pose at every step), joint limits, per-step
   velocity and acceleration bounds, and the swept collision term;
2. finds a collision-free goal state by IK on those terminal constraints, an obstacle-avoiding base
   path by A* on the base footprint, and interpolates the initial trajectory;
3. solves by trust-region SQP on OSQP (:mod:`~vkc_up.motion.trajopt.solver`), retrying from another
   IK goal on failure;
4. accepts the result only if an independent check passes: limits, step bounds, goal tolerance,
   chain closure at every step *and* at interpolated states, and the world's own dense collision
   re-check (:func:`vkc_up.motion.world.dense_path_contacts`, ≤ 1 cm / 0.01 rad sub-steps). A
   trajectory failing any of these is never returned as a success; the reason names the check.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.trajopt.bullet_model import BulletModel
from vkc_up.motion.trajopt.collision import CollisionOptions, CollisionTerm
from vkc_up.motion.trajopt.goals import JointTarget, PoseError, PoseTarget
from vkc_up.motion.trajopt.init import (
    GridOptions,
    IKOptions,
    base_path,
    chain_continuation,
    goal_ik,
    interpolate_trajectory,
    resample_polyline,
)
from vkc_up.motion.trajopt.problem import StepTerm, TrajOptProblem
from vkc_up.motion.trajopt.solver import SQPOptions, TrajOptResult, solve_sqp

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.world import Body, World

__all__ = [
    "JointGoal",
    "LinkHold",
    "PoseGoal",
    "TrajOptOptions",
    "TrajOptPlan",
    "plan_trajopt",
    "verify_trajectory",
]


@dataclass
class PoseGoal:
    """Link ``link`` at world pose ``pose`` at q_T (Eq. 4), within tolerances, free axes allowed.

    Attributes:
        link: constrained link of the VKC body (end-effector or held object's link).
        pose: 4x4 or (xyz, quat xyzw).
        free: [x, y, z, rx, ry, rz] in the target frame; True = unconstrained.
        pos_tol: per-axis position tolerance (m).
        rot_tol: per-axis rotation tolerance (rad).
    """

    link: str
    pose: object
    free: tuple[bool, ...] = (False,) * 6
    pos_tol: float = 1e-3
    rot_tol: float = 1e-2


@dataclass
class JointGoal:
    """Joint values at q_T (an articulated object's joint): ``|q_j - g_j| <= tol`` (authors ±0.05)."""

    targets: Mapping[str, float]
    tol: float = 0.05


@dataclass
class LinkHold:
    """Closed chain (Eq. 3): ``link`` stays at ``pose`` (default: its pose at q_1) at every step.

    Attributes:
        link: e.g. the articulated object's base link at the tip of the VKC.
        pose: 4x4 / (xyz, quat) or None for the start pose.
        free: axes left free (e.g. a tool-pushed object: x, y, yaw free).
    """

    link: str
    pose: object | None = None
    free: tuple[bool, ...] = (False,) * 6


@dataclass
class TrajOptOptions:
    """Options of :func:`plan_trajopt` (the authors' IROS-2021 numbers where they exist).

    Attributes:
        n_steps: T (authors 30).
        w_vel: velocity weight of every joint (authors 5).
        w_vel_base: velocity weight of base x and y (authors: random 30..49 per problem; we fix 30).
        w_acc: acceleration weight (authors 5).
        max_step: |δq_t| bound per step (authors 0.5).
        max_acc: |δq̇_t| bound per step (authors 0.3).
        collision: :class:`CollisionOptions`.
        sqp: :class:`SQPOptions`.
        ik: :class:`IKOptions` of the goal IK.
        grid: :class:`GridOptions` of the base A*.
        attempts: optimisation attempts, each from a fresh goal IK solution (authors: 5 tries).
        chain_tol: the optimiser's tolerance on the closed-chain rows at the steps (m, rad): twice
            its ``cnt_tolerance``; a grasp made by IK with the wrist at its ±π limit leaves the held
            door off by up to 1.2 mrad at every step, which no iterate could bring under 1e-3 (the
            acceptance check below still holds the chain to 5 mm / 0.02 rad between the steps).
        hold_tol_pos, hold_tol_rot: chain-closure acceptance (m, rad) at steps and between steps.
        bound_tol: slack accepted on limits and step bounds in the final check.
        dense_check: run the world's dense collision re-check before accepting.
        max_evaluations: budget over all attempts, in evaluations (states the optimiser and its
            goal IK evaluate, counted by the world's :class:`~vkc_up.motion.budget.WorkMeter`;
            None: the attempts and the SQP's iteration limits alone).
    """

    n_steps: int = 30
    w_vel: float = 5.0
    w_vel_base: float = 30.0
    w_acc: float = 5.0
    max_step: float = 0.5
    max_acc: float = 0.3
    collision: CollisionOptions = field(default_factory=CollisionOptions)
    sqp: SQPOptions = field(default_factory=SQPOptions)
    ik: IKOptions = field(default_factory=IKOptions)
    grid: GridOptions = field(default_factory=GridOptions)
    attempts: int = 3
    chain_tol: float = 2e-3
    hold_tol_pos: float = 5e-3
    hold_tol_rot: float = 2e-2
    bound_tol: float = 2e-3
    dense_check: bool = True
    max_evaluations: int | None = 360_000


@dataclass
class TrajOptPlan:
    """Result of :func:`plan_trajopt`.

    Attributes:
        success: a trajectory passed every check.
        reason: "" on success, else what failed (IK, solver, which check).
        path: (T, n) joint path (VKC joint names ``joint_names``); on failure the last attempt's
            iterate, for diagnosis only — never execute it.
        joint_names: columns of ``path``.
        cost: Eq. 2 objective.
        time_s: wall time (IK + init + solve + checks).
        attempts: attempts made.
        solver: the last :class:`TrajOptResult`.
        checks: name -> worst value of each acceptance check.
    """

    success: bool
    reason: str
    path: np.ndarray
    joint_names: tuple[str, ...]
    cost: float = float("nan")
    time_s: float = 0.0
    attempts: int = 0
    solver: TrajOptResult | None = None
    checks: dict[str, float] = field(default_factory=dict)


def _weights(names: Sequence[str], base_xy: Sequence[str], opts: TrajOptOptions) -> np.ndarray:
    w = np.full(len(names), float(opts.w_vel))
    for i, n in enumerate(names):
        if n in base_xy:
            w[i] = float(opts.w_vel_base)
    return w


def _relaxed_collision(model: BulletModel, q_start: np.ndarray, opts: CollisionOptions,
                       held_links: Sequence[str] = ()) -> CollisionTerm:
    """Collision term whose margin is lowered for pairs already closer than it at q_1.

    Links in ``held_links`` (closed-chain holds) and the links rigidly fixed to them count as not
    moving in the swept bounds (see :mod:`~vkc_up.motion.trajopt.collision`).
    """
    held: set[int] = set()
    for link in held_links:
        held |= model.body.rigid_group(model.link_index(link))
    term = CollisionTerm(model, opts, held=held)
    model.set(q_start)
    close = term.close_pairs(opts.margin)
    term.set_relax({p.key: min(p.threshold, p.distance - 1e-3) for p in close
                    if p.distance < p.threshold})
    return term


def _relax_at(term: CollisionTerm, model: BulletModel, q: np.ndarray, margin: float) -> None:
    """Lower the margin for pairs a (verified) goal state needs closer than it (a grasp next to a
    door panel): their threshold becomes their distance at the goal, never below zero."""
    model.set(q)
    term.lower_thresholds(term.close_pairs(margin), 0.0)


def _hold_error(holds: Sequence[PoseError], q: np.ndarray) -> tuple[float, float]:
    """Largest (position, rotation) error of the closed-chain holds at state q (constrained axes)."""
    worst_p = worst_r = 0.0
    for h in holds:
        full, _ = h.full(q)
        mask = np.zeros(6, bool)
        mask[h.rows] = True
        worst_p = max(worst_p, float(np.max(np.abs(full[:3][mask[:3]]), initial=0.0)))
        worst_r = max(worst_r, float(np.max(np.abs(full[3:][mask[3:]]), initial=0.0)))
    return worst_p, worst_r


def project_onto_holds(X: np.ndarray, holds: Sequence[PoseError], lower: np.ndarray, upper: np.ndarray,
                       tol: float = 1e-4, iters: int = 5, fixed_cols: Sequence[int] = ()) -> np.ndarray:
    """Rows 1.. of X moved onto the closed-chain holds by least-norm Gauss-Newton steps.

    A continuation's waypoints close the chain to its IK tolerance (1 mm / 0.01 rad), ten times
    the optimiser's constraint tolerance: started there, the SQP spent its penalty rounds on that
    and stopped 0.17 mrad short (door), and no iterate counted as feasible. A row that does not
    converge within ``iters`` steps (each clipped to the limits; a joint the correction needs
    beyond its limit stalls it) is kept as it was: leaving such a joint out made the others swing
    by up to 0.4 rad per step to make up for it (door: wrist 3 at -pi). ``tol`` is ten times below
    the SQP's: PyBullet's single-precision link poses stall the steps near 3e-5. ``fixed_cols``
    (e.g. the object joint, whose value is the goal) are not moved.
    """
    X = np.array(X, float)
    if not holds:
        return X
    free = np.ones(X.shape[1], bool)
    free[list(fixed_cols)] = False
    for t in range(1, len(X)):
        q = X[t].copy()
        for _ in range(iters):
            parts = [h(q) for h in holds]
            e = np.concatenate([p[0] for p in parts])
            if np.max(np.abs(e), initial=0.0) <= tol:
                break
            J = np.vstack([p[1] for p in parts])[:, free]
            q[free] -= J.T @ np.linalg.solve(J @ J.T + 1e-9 * np.eye(len(e)), e)
            q = np.clip(q, lower, upper)
        else:
            e = np.concatenate([h(q)[0] for h in holds])
        if np.max(np.abs(e), initial=0.0) <= tol:
            X[t] = q
    return X


def _swept_clearance(term: CollisionTerm, a: np.ndarray, b: np.ndarray) -> float:
    """Smallest signed distance of a close pair over the term's swept samples of segment a -> b."""
    rows, _ = term.swept_pairs(np.stack([a, b]))
    return min((p.distance for _v, _si, _a, p in rows.values()), default=np.inf)


def thin_path(X: np.ndarray, n_steps: int, holds: Sequence[PoseError], term: CollisionTerm,
              opts: "TrajOptOptions") -> np.ndarray:
    """About ``n_steps`` of the rows of path ``X`` (first and last kept), each straight segment
    between kept rows as feasible as the path's own.

    A row is skipped only if the shortcut over it keeps the closed chain within the acceptance
    tolerances at interior points and stays at least 2 mm clear at the collision term's swept
    samples; otherwise the path's own segment is kept. Picking every k-th row instead let a
    door-opening base cut the corner of the doorway between two waypoints of a closed-chain
    continuation, so the optimiser started (and stayed) infeasible.
    """
    X = np.asarray(X, float)
    N = len(X)
    if N <= n_steps:
        return X
    stride = (N - 1) / max(n_steps - 1, 1)
    keep, i = [0], 0

    def ok(i: int, j: int) -> bool:
        for a in (0.25, 0.5, 0.75):
            pe, re = _hold_error(holds, (1 - a) * X[i] + a * X[j])
            if pe > opts.hold_tol_pos or re > opts.hold_tol_rot:
                return False
        return _swept_clearance(term, X[i], X[j]) >= 2e-3

    while i < N - 1:
        j = min(N - 1, max(i + 1, int(round(len(keep) * stride))))
        while j > i + 1 and not ok(i, j):
            j -= 1
        keep.append(j)
        i = j
    term.model.invalidate()
    return X[keep]


def _relax_along(term: CollisionTerm, X: np.ndarray, floor: float) -> None:
    """As :func:`_relax_at` for every swept sample of trajectory X (steps and between them)."""
    rows, _ = term.swept_pairs(np.asarray(X, float))
    term.lower_thresholds([p for _v, _si, _a, p in rows.values()], floor)


def _worst_hold_error(holds: Sequence[PoseError], X: np.ndarray) -> tuple[float, float]:
    """Largest (position, angle) error of the held links at the steps and at three interior
    points of each segment."""
    worst_p = worst_r = 0.0
    if not holds:
        return worst_p, worst_r
    for t in range(X.shape[0]):
        qs = [X[t]] + ([(1 - a) * X[t] + a * X[t + 1] for a in (0.25, 0.5, 0.75)]
                       if t + 1 < X.shape[0] else [])
        for q in qs:
            pe, re = _hold_error(holds, q)
            worst_p, worst_r = max(worst_p, pe), max(worst_r, re)
    return worst_p, worst_r


def verify_trajectory(problem: TrajOptProblem, X: np.ndarray, model: BulletModel,
                      holds: Sequence[PoseError], goal_terms: Sequence[StepTerm],
                      opts: TrajOptOptions) -> tuple[dict[str, float], str]:
    """Independent acceptance checks of a trajectory. Returns (check -> worst value, failure or "")."""
    X = np.asarray(X, float)
    checks: dict[str, float] = {}
    tol = opts.bound_tol
    lo_v = float(np.max(problem.lower - X)) if X.size else 0.0
    hi_v = float(np.max(X - problem.upper)) if X.size else 0.0
    checks["limits"] = max(lo_v, hi_v, 0.0)
    if checks["limits"] > tol:
        return checks, f"joint limit exceeded by {checks['limits']:.3g}"
    if not np.allclose(X[0], problem.q_start, atol=1e-9):
        return checks, "first state differs from the start state"
    d1 = np.abs(np.diff(X, axis=0)) - problem.max_step
    checks["velocity"] = float(max(d1.max(), 0.0)) if d1.size else 0.0
    if checks["velocity"] > tol:
        return checks, f"per-step velocity bound exceeded by {checks['velocity']:.3g}"
    if problem.max_acc is not None and X.shape[0] >= 3:
        d2 = np.abs(np.diff(X, n=2, axis=0)) - problem.max_acc
        checks["acceleration"] = float(max(d2.max(), 0.0))
        if checks["acceleration"] > tol:
            return checks, f"per-step acceleration bound exceeded by {checks['acceleration']:.3g}"
    g = 0.0
    for term in goal_terms:
        v = term.evaluate(X)
        g = max(g, float(v.max()) if v.size else 0.0)
    checks["goal"] = max(g, 0.0)
    if checks["goal"] > opts.sqp.cnt_tolerance:
        return checks, f"goal not reached (tolerance exceeded by {checks['goal']:.3g})"
    worst_p, worst_r = _worst_hold_error(holds, X)
    checks["chain_pos"], checks["chain_rot"] = worst_p, worst_r
    if worst_p > opts.hold_tol_pos or worst_r > opts.hold_tol_rot:
        return checks, (f"closed chain broken: link held off its pose by {worst_p * 1000:.1f} mm / "
                        f"{worst_r:.3g} rad")
    if opts.dense_check:
        from vkc_up.motion.world import dense_path_contacts

        bad = dense_path_contacts(model.world, model.body, model.joint_names, X)
        model.invalidate()
        checks["dense_collisions"] = float(len(bad))
        if bad:
            i, c = bad[0]
            return checks, f"dense collision re-check failed between steps {max(i - 1, 0)} and {i}: {c}"
    return checks, ""


def plan_trajopt(world: "World", body: "str | Body", joint_names: Sequence[str], q_start: Sequence[float],
                 goals: Sequence[PoseGoal | JointGoal], holds: Sequence[LinkHold] = (), *,
                 base_joints: Sequence[str] | None = None, fixed: Mapping[str, float] | None = None,
                 q_goal: Sequence[float] | None = None, options: TrajOptOptions | None = None,
                 rng: np.random.Generator | None = None, w_vel: Sequence[float] | None = None,
                 w_acc: Sequence[float] | None = None, X_init: np.ndarray | None = None) -> TrajOptPlan:
    """Plan a trajectory of the VKC body by trajectory optimisation (paper Eq. 2-4).

    Args:
        world: the PyBullet world (its ACM decides which pairs may collide).
        body: the VKC body.
        joint_names: planned joints (trajectory columns), VKC order.
        q_start: q_1, one value per planned joint.
        goals: goal constraints at q_T (at least one).
        holds: closed-chain constraints at every step.
        base_joints: (x, y[, yaw]) base joint names among ``joint_names`` (weighted apart; used for the
            A* initialisation); None when the base does not move (non-VKC arm phase).
        fixed: values of unplanned movable joints of the body.
        q_goal: a goal state to initialise from (skips the goal IK on the first attempt).
        options: :class:`TrajOptOptions`.
        rng: randomness (IK restarts); default ``default_rng(0)``.
        w_vel, w_acc: explicit per-joint weights, overriding the options (validated).
        X_init: a path (k, n) from q_start to initialise the first attempt from (e.g. a closed-chain
            continuation); used as it is if it has T rows; with more, thinned to about T of its
            own rows (:func:`thin_path`; T becomes the number kept); with fewer, resampled to T
            steps uniformly along its length. Pairs closer than the collision margin along it
            (at its steps and the swept samples between them) get their margin lowered to their
            distance there (never below 1 mm), as for a goal state that needs them closer.

    Returns:
        TrajOptPlan (``success`` False with a reason for an infeasible or unsolved problem).

    Raises:
        MotionError: malformed input (unknown joints or links, wrong lengths, negative weights, T < 2).
    """
    t0 = time.perf_counter()
    rng = rng if rng is not None else np.random.default_rng(0)
    run = _Planning(world, body, joint_names, q_start, goals, holds, base_joints, fixed,
                    options or TrajOptOptions(), w_vel, w_acc, X_init, t0)
    return run.start_problem() or run.attempts(q_goal, rng)


class _Planning:
    """One :func:`plan_trajopt` call: the problem built from its arguments (model, holds, goal and
    collision terms, the initial path) and the attempts that solve it."""

    def __init__(self, world, body, joint_names, q_start, goals, holds, base_joints, fixed,
                 opts: TrajOptOptions, w_vel, w_acc, X_init, t0: float) -> None:
        self.world, self.opts, self.goals, self.t0 = world, opts, goals, t0
        names = self.names = tuple(joint_names)
        if not goals:
            raise MotionError("trajopt: no goal given (need a PoseGoal or a JointGoal)")
        model = self.model = BulletModel(world, body, names, fixed)
        q1 = self.q1 = np.asarray(q_start, float).reshape(-1)
        if q1.shape != (len(names),):
            raise MotionError(f"trajopt: q_start has {q1.size} values for {len(names)} joints "
                              f"{list(names)}")
        self.base_joints = tuple(base_joints or ())
        for n in self.base_joints:
            if n not in names:
                raise MotionError(f"trajopt: base joint {n!r} is not among the planned joints "
                                  f"{list(names)}")
        base_xy = self.base_joints[:2]
        self.hold_fns: list[PoseError] = []
        for h in holds:
            pose = h.pose if h.pose is not None else model.link_pose(h.link, q1)
            self.hold_fns.append(PoseError(model, h.link, pose, h.free))
        self.coll = _relaxed_collision(model, q1, opts.collision, [h.link for h in holds])
        self.Xi = self._initial_path(X_init)
        opts = self.opts
        self.problem = TrajOptProblem(
            names, q1, n_steps=opts.n_steps, lower=model.lower, upper=model.upper,
            w_vel=_weights(names, base_xy, opts) if w_vel is None else w_vel,
            w_acc=opts.w_acc if w_acc is None else w_acc,
            max_step=opts.max_step, max_acc=opts.max_acc,
        )
        self.goal_terms, self.ik_fns = self._goal_terms(goals)
        chain_terms = [StepTerm(f"chain{k}", fn, range(opts.n_steps), "eq", 10.0,
                                tolerance=opts.chain_tol) for k, fn in enumerate(self.hold_fns)]
        self.ik_fns.extend((fn, "eq") for fn in self.hold_fns)
        self.problem.terms = self.goal_terms + chain_terms + [self.coll]
        self.ix = [names.index(n) for n in base_xy] if len(base_xy) == 2 else None
        self.wrap = [i for i, n in enumerate(names) if model.body.joint_type[n] == "revolute"
                     and model.upper[i] - model.lower[i] >= 2 * np.pi - 0.02]

    def _initial_path(self, X_init):
        """X_init checked, and thinned to about T of its own rows (T becomes the number kept)."""
        if X_init is None:
            return None
        Xi = np.asarray(X_init, float)
        if Xi.ndim != 2 or Xi.shape[1] != len(self.names) or len(Xi) < 1:
            raise MotionError(f"trajopt: X_init must be (k, {len(self.names)}), got shape {Xi.shape}")
        if len(Xi) > self.opts.n_steps:  # its own rows, T of them or more where shortcuts are worse
            Xi = thin_path(Xi, self.opts.n_steps, self.hold_fns, self.coll, self.opts)
            self.opts = replace(self.opts, n_steps=len(Xi))
        return Xi

    def _goal_terms(self, goals) -> tuple[list[StepTerm], list]:
        goal_terms: list[StepTerm] = []
        ik_fns = []
        for k, gspec in enumerate(goals):
            if isinstance(gspec, PoseGoal):
                self.model.link_index(gspec.link)
                fn = PoseTarget(self.model, gspec.link, gspec.pose, gspec.free, gspec.pos_tol,
                                gspec.rot_tol)
                coeff = 10.0
            elif isinstance(gspec, JointGoal):
                fn = JointTarget(self.names, dict(gspec.targets), gspec.tol)
                coeff = 100.0
            else:
                raise MotionError(f"trajopt: goal {k} has unsupported type {type(gspec).__name__}")
            goal_terms.append(StepTerm(f"goal{k}", fn, [-1], "ineq", coeff))
            ik_fns.append((fn, "ineq"))
        return goal_terms, ik_fns

    def start_problem(self) -> TrajOptPlan | None:
        """A failed plan if q_1 is in collision (reported, not optimised away), else None."""
        from vkc_up.motion.world import dense_path_contacts

        q1 = self.q1
        bad0 = dense_path_contacts(self.world, self.model.body, self.names, q1[None])
        self.model.invalidate()
        if not bad0:
            return None
        return TrajOptPlan(False, f"start state in collision: {bad0[0][1]}",
                           np.repeat(q1[None], self.opts.n_steps, 0), self.names,
                           time_s=time.perf_counter() - self.t0)

    def _chain_joint(self, q_goal):
        """(column, value) of the object joint a closed chain drives to a goal value: the first
        attempt then starts from a continuation along it (chain restored and collisions pushed out
        at every step), not from a goal IK. None otherwise."""
        chain_joint = None
        if self.hold_fns and q_goal is None:
            for gspec in self.goals:
                if isinstance(gspec, JointGoal) and len(gspec.targets) == 1:
                    (jn, jv), = gspec.targets.items()
                    chain_joint = (self.names.index(jn), float(jv))
        return chain_joint

    def attempts(self, q_goal, rng: np.random.Generator) -> TrajOptPlan:
        """Up to ``attempts`` initial paths optimised and checked; the first accepted one."""
        opts, names, t0 = self.opts, self.names, self.t0
        reasons: list[str] = []
        last: TrajOptResult | None = None
        X = np.repeat(self.q1[None], opts.n_steps, 0)
        checks: dict[str, float] = {}
        chain_joint = self._chain_joint(q_goal)
        attempt = 0
        meter, mark, cap = self.world.meter, self.world.meter.count, opts.max_evaluations
        spent_all = (lambda: False) if cap is None else (lambda: meter.count - mark > cap)
        for attempt in range(1, opts.attempts + 1):
            if spent_all():
                reasons.insert(0, f"budget of {cap} evaluations spent after {attempt - 1} attempts")
                attempt -= 1
                break
            X0, why = self._start_path(attempt, q_goal, chain_joint, rng)
            if X0 is None:
                reasons.append(f"attempt {attempt}: {why}")
                continue
            last = solve_sqp(self.problem, X0, opts.sqp, out_of_budget=spent_all)
            X = last.trajectory
            self.model.invalidate()
            if not last.success:
                reasons.append(f"attempt {attempt}: optimiser failed: {last.reason}")
                continue
            checks, why = verify_trajectory(self.problem, X, self.model, self.hold_fns,
                                            self.goal_terms, opts)
            if not why:
                return TrajOptPlan(True, "", X, names, self.problem.cost(X),
                                   time.perf_counter() - t0, attempt, last, checks)
            reasons.append(f"attempt {attempt}: rejected by the acceptance check: {why}")
        return TrajOptPlan(False, "; ".join(reasons) or "no attempt made", X, names,
                           self.problem.cost(X), time.perf_counter() - t0, attempt, last, checks)

    def _start_path(self, attempt: int, q_goal, chain_joint, rng):
        """The initial trajectory of ``attempt``: the given path (first attempt), a closed-chain
        continuation (first attempt of an object-joint goal), else the interpolation to a goal
        state (``q_goal`` first, then goal IK from random seeds). (X0, "") or (None, why)."""
        opts, model, q1, coll = self.opts, self.model, self.q1, self.coll
        if attempt == 1 and self.Xi is not None:
            Xi = self.Xi
            # exactly T rows are taken as they are (e.g. waypoints on the closed-chain manifold)
            X0 = Xi.copy() if len(Xi) == opts.n_steps else resample_polyline(Xi, opts.n_steps)
            X0[0] = q1
            if self.hold_fns:
                X0 = project_onto_holds(X0, self.hold_fns, model.lower, model.upper,
                                        fixed_cols=[] if chain_joint is None else [chain_joint[0]])
                model.invalidate()
            # pairs the given path passes closer than the margin (a wrist by a door frame), at
            # its steps or between them, keep the clearance it has, but at least 1 mm: with 0,
            # the sampled sweep let links graze walls between samples; 3 mm made the door
            # infeasible (the closed chain holds the wrist closer to the door frame)
            _relax_along(coll, X0, floor=1e-3)
            model.invalidate()
            return X0, ""
        if attempt == 1 and q_goal is not None:
            qg = np.asarray(q_goal, float).reshape(-1)
            if qg.shape != q1.shape:
                raise MotionError(f"trajopt: q_goal has {qg.size} values for {len(self.names)} "
                                  "joints")
        elif attempt == 1 and chain_joint is not None:
            X0 = chain_continuation(self.hold_fns, chain_joint[0], chain_joint[1], q1, opts.n_steps,
                                    model.lower, model.upper, avoid=coll.state_residual,
                                    options=opts.ik)
            model.invalidate()
            return X0, ""
        else:
            seed = q1 if attempt == 1 else q1 + rng.uniform(-1.0, 1.0, q1.size) * 0.5
            qg, why = goal_ik(self.ik_fns, seed, model.lower, model.upper, rng,
                              is_valid=lambda q: coll.state_clearance(q) >= 0.0, options=opts.ik,
                              avoid=coll.state_residual)
            if qg is None:
                return None, why
        _relax_at(coll, model, qg, opts.collision.margin)
        xy = None
        if self.ix is not None:
            xy, _why = base_path(model, self.base_joints, q1, qg, opts.grid)
        X0 = interpolate_trajectory(q1, qg, opts.n_steps, xy, tuple(self.ix) if self.ix else None,
                                    self.wrap, model.lower, model.upper)
        return X0, ""
