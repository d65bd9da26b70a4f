"""From task plan to motion (paper Section IV-A, Fig. 3): the action runner.

:class:`ActionRunner` is the core every action handler works through: the scene
(:class:`~vkc_up.motion.session.MotionSession`), the options in effect, the random generator, IK
goals (:meth:`ActionRunner.ik_goals`), the path producer (:meth:`ActionRunner.plan_to`, RRT-Connect
here, trajectory optimisation in :class:`~vkc_up.motion.trajopt.backend.TrajOptRunner`), the
closed-chain motion of a held articulated object (:meth:`ActionRunner.operate`), results and
failures. :meth:`ActionRunner.execute` looks the action's handler up in a
:class:`~vkc_up.motion.registry.HandlerRegistry`; the default one (:func:`default_registry`) holds

* the VKC actions (:mod:`vkc_up.motion.vkc_actions`: ``goto-vkc``, ``pick-vkc``, ``place-vkc``),
* the conventional encoding's actions (:mod:`vkc_up.motion.baseline`: ``move``, ``pick``,
  ``place``, ``open``, ``close``, base and arm planned apart),
* tool use (:mod:`vkc_up.motion.tool_use`): the place of an object held through a tool is a planar
  push, and the conventional ``move`` before a pick through a held tool drives so that the tool
  reaches the object.

:meth:`ActionRunner.execute_plan` runs a whole plan with retries, a joint-goal tolerance and
backtracking (:mod:`vkc_up.motion.plan_exec`), as the pipeline does.

Every action returns an :class:`~vkc_up.motion.results.ActionResult`. Bad input (an object not in
the scene, placing an object the robot does not hold, unknown action or state) raises
:class:`~vkc_up.errors.MotionError` naming the action. A planning failure (no IK, timeout, start or
goal in collision, constraint violated) raises MotionError too when ``MotionOptions.strict`` is set,
otherwise it is returned as an unsuccessful result. The scene is changed only by a successful action.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import replace
from typing import Callable, Iterator, Mapping, Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion import baseline, tool_use, vkc_actions
from vkc_up.motion.base_seeds import gives_base_poses, make_seeder
from vkc_up.motion.budget import MIN_IK, MIN_SEARCH, Start
from vkc_up.motion.articulated import closure_errors, follow_object_joint
from vkc_up.motion.ik import IKTarget, Jacobian, quat_to_matrix, solve_ik
from vkc_up.motion.options import MotionOptions
from vkc_up.motion.plan_options import PlanExecutionOptions
from vkc_up.motion.plan_exec import PlanExecution, PlanExecutor, PlanStep
from vkc_up.motion.registry import HandlerRegistry, parse_action
from vkc_up.motion.results import ActionResult, ChainHold, arm_cost, base_cost, split_path
from vkc_up.motion.rrt import PathResult, plan_rrt_connect
from vkc_up.motion.session import MotionSession
from vkc_up.robots.layout import seed_radius

__all__ = ["ActionRunner", "MotionOptions", "PlanExecutionOptions", "default_registry",
           "parse_action", "rotation_angle"]


def default_registry() -> HandlerRegistry:
    """The handlers of every action the domains produce; tool use first, so that it takes over
    the places and moves it applies to."""
    reg = HandlerRegistry()
    tool_use.register(reg)
    vkc_actions.register(reg)
    baseline.register(reg)
    return reg


class ActionRunner:
    """Instantiates plan actions on a :class:`MotionSession` (see the module docstring).

    Args:
        session: the scene.
        options: :class:`MotionOptions`.
        seed: seed of the ``numpy.random.default_rng`` used for IK seeds and OMPL.
        handlers: the :class:`~vkc_up.motion.registry.HandlerRegistry` (default:
            :func:`default_registry`).

    Attributes:
        history: every result :meth:`execute` returned, in order.
        planned_paths: object -> closed-chain path (rows, names: robot joints then the object joint
            in its own convention) planned before the object was picked (the look-ahead, the
            baseline's base sampling); the place that moves the object uses it if it still holds.
        reach_hint: the look-ahead's reachability check, ``(start, goals, PathResult)``, reused by
            :meth:`plan_to` when the pick plans from that start to those goals (consumed by the
            next :meth:`plan_to`).
        baseline: the conventional actions' state (:class:`~vkc_up.motion.baseline.BaselineState`).
        ik_details: the last :meth:`ik_goals`' seeds and rejections (a failed reach's details).
    """

    def __init__(self, session: MotionSession, options: MotionOptions | None = None,
                 seed: int = 0, handlers: HandlerRegistry | None = None) -> None:
        self.session = session
        self._own_options = options or MotionOptions()
        self._active: MotionOptions | None = None
        self.rng = np.random.default_rng(seed)
        self.handlers = handlers or default_registry()
        self.history: list[ActionResult] = []
        self.planned_paths: dict[str, tuple[np.ndarray, list[str]]] = {}
        self.reach_hint: tuple[np.ndarray, list[dict[str, float]], PathResult] | None = None
        self.baseline = baseline.BaselineState()
        self.ik_details: dict = {}

    # ------------------------------------------------------------------ options
    @property
    def options(self) -> MotionOptions:
        """The options in effect: those of the running :meth:`using` scope (an :meth:`execute`
        with a budget or strictness of its own), else the runner's."""
        return self._active if self._active is not None else self._own_options

    @options.setter
    def options(self, value: MotionOptions) -> None:
        self._own_options = value

    @contextmanager
    def using(self, options: MotionOptions) -> Iterator[MotionOptions]:
        """Run the block with ``options`` in effect (the runner's own options are not touched)."""
        outer, self._active = self._active, options
        try:
            yield options
        finally:
            self._active = outer

    # ------------------------------------------------------------------ dispatch
    def execute(self, action: str, next_action: str | None = None, *,
                evaluations: int | None = None, strict: bool | None = None) -> ActionResult:
        """Instantiate and plan one action; on success the scene moves to its end state.

        Args:
            action: the PDDL action, e.g. ``"(pick-vkc drawer0 drawer0_closed vkc)"``.
            next_action: the plan's following action, if any (the pick look-ahead and the move
                before a pick through a tool use it).
            evaluations: this call's budget in evaluations (default ``options.budget.evaluations``).
            strict: this call's strictness (default ``options.strict``).

        Raises:
            MotionError: bad input (the message names the action), an unknown action, or a
                planning failure when strict.
        """
        name, args = parse_action(action)
        label = f"({name} {' '.join(args)})"
        handler = self.handlers.resolve(name, label, self, args, next_action)
        changes = {} if strict is None else {"strict": strict}
        if evaluations is not None:
            changes["budget"] = replace(self.options.budget, evaluations=int(evaluations))
        with self.using(replace(self.options, **changes) if changes else self.options):
            res = handler(self, label, args, next_action)
        self.history.append(res)
        return res

    def execute_plan(self, plan: Sequence[str], options: PlanExecutionOptions | None = None,
                     on_step: Callable[[PlanStep], None] | None = None) -> PlanExecution:
        """Execute a plan's actions in order with retries, the joint-goal tolerance and
        backtracking (:mod:`vkc_up.motion.plan_exec`); stops after the first action that fails.

        Failures do not raise (the attempts run non-strictly); the returned
        :class:`~vkc_up.motion.plan_exec.PlanExecution` iterates over the results of the actions
        that ran (the last one failed if the plan did not succeed).
        """
        return PlanExecutor(self, options, on_step).run(plan)

    # ------------------------------------------------------------------ helpers
    def start(self) -> Start:
        """The start of an action: its budget counts evaluations from here."""
        return Start.now(self.session.world.meter)

    def left(self, t0: Start) -> int:
        """Evaluations left of the action's budget (started at ``t0``); may be negative."""
        return self.options.budget.evaluations - t0.spent()

    def fail(self, label: str, kind: str, reason: str, t0: Start, *, strict: bool | None = None,
             **details) -> ActionResult:
        """A failed result, or MotionError in strict mode (``strict`` overrides the options')."""
        if self.options.strict if strict is None else strict:
            raise MotionError(f"{label}: {reason}")
        return ActionResult(label, kind, False, reason, time_s=t0.seconds(), details=details)

    def local_state(self, label: str, obj, symbol: str):
        """The object's joint state named by a PDDL state symbol (``<obj>_<state>`` or ``<state>``)."""
        local = symbol[len(obj.name) + 1:] if symbol.startswith(obj.name + "_") else symbol
        for st in obj.states:
            if st.name == local:
                return st
        raise MotionError(f"{label}: object {obj.name!r} has no state {symbol!r} "
                          f"(has {', '.join(obj.name + '_' + s.name for s in obj.states)})")

    def grasp_target(self, obj) -> tuple[np.ndarray, np.ndarray]:
        """World pose (xyz, quat) the chain's tip must reach to grasp ``obj``."""
        from vkc_up.kinematics import se3

        s = self.session
        T_att = se3.pose_to_matrix(*s.world.link_pose(obj.name, obj.grasp.link)) \
            if obj.name in s.world.bodies else \
            se3.pose_to_matrix(*s.world.link_pose(s.body, obj.grasp.link))
        T = T_att @ se3.pose_to_matrix(obj.grasp.pose.xyz, obj.grasp.pose.quat)
        return se3.matrix_to_pose(T)

    def base_seed_bounds(self, xy: Sequence[float]) -> dict[str, tuple[float, float]]:
        """IK seed box for the base around a target position."""
        r = self.options.base_seed_radius
        if r is None:
            r = seed_radius(self.session.robot)
        bx, by, byaw = self.session.base_joints
        return {bx: (xy[0] - r, xy[0] + r), by: (xy[1] - r, xy[1] + r), byaw: (-math.pi, math.pi)}

    def base_bounds(self, start: Mapping[str, float],
                    goals: Sequence[Mapping[str, float]]) -> dict[str, tuple[float, float]]:
        """The base's RRT search box: start and goals plus a margin; in a task that gives no base
        poses (a user's scene) also every obstacle plus that margin, since a goal found by the
        seeder beside one table may be reached only round another, outside the start-goal box."""
        m = self.options.base_bounds_margin
        s = self.session
        extra: list[np.ndarray] = []
        if not gives_base_poses(s.task):
            for ob in s.task.obstacles:
                extra.extend(s.world.aabb(ob.name))
        out = {}
        for k, n in enumerate(s.base_joints[:2]):
            vals = [start[n]] + [g[n] for g in goals] + [float(p[k]) for p in extra]
            out[n] = (min(vals) - m, max(vals) + m)
        return out

    def ik_goals(self, joints: Sequence[str], target: IKTarget, t0: Start, *,
                 seed_bounds: Mapping[str, tuple[float, float]] | None = None,
                 accept=None, budget: int | None = None, quality: bool = True,
                 n_solutions: int | None = None) -> tuple[list[dict[str, float]], str, float]:
        """Verified IK goals for ``target`` over ``joints``: good ones (away from limits and
        singularities) first, each group cheapest first (L1 from the current q).

        Args:
            budget: the IK's evaluations (default: ``ik_share`` of the action's budget; at most 60 %
                of what is left of it either way).
            quality: spend ``quality_share`` of them on goals that pass both quality tests first.
            n_solutions: goals to collect (default ``options.ik_solutions``).

        With base joints among ``joints``, no ``accept`` test and a task that gives no base poses
        (a user's scene), the random seeds come from a
        :class:`~vkc_up.motion.base_seeds.BaseSeeder` (bases where the arm reaches the target,
        outside the obstacles, whole posture collision-free) within ``seed_bounds``, and the base
        is kept out of the obstacles' footprints while iterating; the search for well-posed goals
        takes the seeder's reach-sample postures only (:meth:`BaseSeeder.restart
        <vkc_up.motion.base_seeds.BaseSeeder.restart>`).

        Returns:
            (goals, reason if there are none: one line, IK time); :attr:`ik_details` holds the
            seeds tried and why they were rejected.
        """
        opt = self.options
        n = opt.ik_solutions if n_solutions is None else n_solutions
        total = max(MIN_SEARCH, int(min(opt.budget.evaluations * opt.ik_share if budget is None else budget,
                                        0.6 * self.left(t0))))
        s = self.session
        cur = s.world.get_q(s.body, joints)
        seeder = None
        self.ik_details = {}
        base = any(j in joints for j in s.base_joints)
        # An acceptance test asks more of a base than reaching (the arm alone must follow a handle
        # from it: the conventional encoding's base sampling), so its seeds keep the whole box; so
        # do tasks laid out with base poses, whose results compare with the authors' box seeding.
        if base and accept is None and not gives_base_poses(s.task):
            t_seed = time.perf_counter()
            seeder, why = make_seeder(s, joints, target, self.rng, seed_bounds)
            if why:
                self.ik_details = {"base_seeds": seeder.stats.as_dict()} if seeder is not None else {}
                return [], why, time.perf_counter() - t_seed

        def good_quality(q) -> bool:
            m, w = self.candidate_quality(q, target.link)
            return m >= opt.limit_margin and w >= opt.min_manipulability

        def solve(evaluations: float, test):
            return solve_ik(s.world, s.body, joints, target, rng=self.rng, seed_bounds=seed_bounds,
                            options=replace(opt.ik, max_evaluations=int(evaluations)), accept=test,
                            n_solutions=n, seed_sampler=seeder,
                            seed_filter=self._free_base_seed if base and seeder is None else None,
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
        self.ik_details = {"ik": r.details, **({"base_seeds": seeder.stats.as_dict()} if seeder else {})}
        if not r.success:
            return [], r.reason, r.time_s
        flags = [good_quality(q) for q in r.candidates]
        good = [q for q, f in zip(r.candidates, flags) if f]
        rest = [q for q, f in zip(r.candidates, flags) if not f]

        def l1(q):
            return sum(abs(q[j] - cur[j]) for j in joints)

        return sorted(good, key=l1) + sorted(rest, key=l1), "", r.time_s

    def _free_base_seed(self, q: Mapping[str, float]) -> bool:
        """A box seed is kept if the robot, at the seed's base and its current arm configuration,
        is collision-free (base seeds inside tables are redrawn)."""
        s = self.session
        b = s.body
        saved = s.world.get_q(b, s.base_joints)
        try:
            s.world.set_q(b, {n: q[n] for n in s.base_joints if n in q})
            return not s.world.in_collision()
        finally:
            s.world.set_q(b, saved)

    def candidate_quality(self, q: Mapping[str, float], link: str) -> tuple[float, float]:
        """(smallest arm-joint distance to a limit, arm manipulability sqrt(det(J J^T))) at ``q``."""
        s = self.session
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

    def rrt_connect(self, joints: Sequence[str], goals: Sequence[Mapping[str, float]], t0: Start,
                    bounds: Mapping[str, tuple[float, float]] | None = None,
                    cap: int | None = None) -> PathResult:
        """RRT-Connect from the current values to any of ``goals`` within the action's budget left
        (at most ``cap`` evaluations if given). Every back-end has it: the look-ahead's
        reachability check uses it (:class:`~vkc_up.motion.lookahead.LookaheadPlanner`)."""
        s = self.session
        left = self.left(t0)
        if cap is not None:
            left = min(left, cap)
        rrt = replace(self.options.rrt, max_evaluations=max(MIN_SEARCH, int(left)))
        start = s.world.get_q(s.body, joints)
        return plan_rrt_connect(s.world, s.body, joints, start, list(goals), rng=self.rng,
                                bounds=bounds, options=rrt)

    def plan_to(self, joints: Sequence[str], goals: Sequence[Mapping[str, float]], t0: Start,
                bounds: Mapping[str, tuple[float, float]] | None = None,
                cap: int | None = None) -> PathResult:
        """The path producer: :meth:`rrt_connect`, or the :attr:`reach_hint`'s path when the
        look-ahead planned this very query already."""
        s = self.session
        hint, self.reach_hint = self.reach_hint, None
        if hint is not None:
            h_start, h_goals, h_res = hint
            q_now = s.world.get_q(s.body, joints)
            now = np.array([q_now[n] for n in joints])
            if list(joints) == list(h_res.joint_names) and np.array_equal(now, h_start) and \
                    [dict(g) for g in goals] == h_goals:
                return h_res
        return self.rrt_connect(joints, goals, t0, bounds, cap)

    def result(self, label: str, kind: str, names: Sequence[str], path: np.ndarray, t0: Start,
               **details) -> ActionResult:
        """A successful result for a path over ``names`` (the other VKC joints at their values)."""
        s = self.session
        full_names = s.vkc.joint_names
        cur = s.vkc.q
        full = np.empty((len(path), len(full_names)))
        for i, n in enumerate(full_names):
            full[:, i] = path[:, list(names).index(n)] if n in names else cur[n]
        robot_map = dict(zip(s.base_joints, ("base_x", "base_y", "base_yaw")))
        robot_map.update({n: n for n in s.arm_joints})
        obj_map = {}
        for n, e in s.joint_map.joints.items():
            if e.source is not None and e.owner not in ("virtual_base", "robot"):
                obj_map[n] = (f"{e.owner}/{e.source}", 1.0 / e.sign, -e.offset / e.sign)
        rp, op = split_path(full, full_names, robot_map, obj_map)
        xy = np.column_stack([rp["base_x"], rp["base_y"]])
        arm = np.column_stack([rp[n] for n in s.arm_joints])
        return ActionResult(label, kind, True, "", list(full_names), full, rp, op,
                            base_cost=base_cost(xy), arm_cost=arm_cost(arm),
                            time_s=t0.seconds(), details=details)

    def reach(self, label: str, kind: str, obj, t0: Start, joints: Sequence[str], *,
              whole_body: bool, accept=None, goals=None, cap: int | None = None,
              strict: bool | None = None) -> ActionResult:
        """IK to the grasp pose of ``obj`` over ``joints``, then a path there; sets the end state.

        ``goals`` (verified grasp configurations, e.g. from the look-ahead) replace the IK;
        ``strict`` overrides the options' strictness."""
        s = self.session
        xyz, quat = self.grasp_target(obj)
        target = IKTarget(s.vkc.tip_link, xyz, quat)
        seeds = self.base_seed_bounds(xyz) if whole_body else None
        if goals:
            why, t_ik, self.ik_details = "", 0.0, {}
        else:
            goals, why, t_ik = self.ik_goals(joints, target, t0, seed_bounds=seeds, accept=accept)
        if not goals:
            return self.fail(label, kind, f"no IK for the grasp of {obj.name!r} at "
                             f"({xyz[0]:.2f}, {xyz[1]:.2f}, {xyz[2]:.2f}): {why}", t0,
                             strict=strict, ik_time_s=t_ik, **self.ik_details)
        bounds = self.base_bounds(s.vkc.q, goals) if whole_body else None
        res = self.plan_to(joints, goals, t0, bounds, cap=cap)
        if not res.success:
            return self.fail(label, kind, res.reason, t0, strict=strict, ik_time_s=t_ik)
        out = self.result(label, kind, joints, res.path, t0, ik_time_s=t_ik,
                          rrt_time_s=res.time_s, ik_goals=len(goals),
                          states_checked=res.states_checked, **self.ik_details)
        out.goal_index = res.goal_index
        s.set_q(dict(zip(joints, res.path[-1])))
        return out

    # ------------------------------------------------------------------ closed chain
    def near_ik(self, q_from: Mapping[str, float], target: IKTarget, *, budget: int,
                spread: float = 0.4, joints: Sequence[str] | None = None,
                n_solutions: int = 3) -> dict[str, float] | None:
        """A verified, collision-free IK solution for ``target`` near ``q_from``: seeded at it first,
        then at random within ``spread`` (m / rad) of it; the base is dear (5 times an arm joint),
        so a seed's base stays where it was drawn and the arm does the reaching; of up to
        ``n_solutions`` found, the nearest (L1); None if none within ``budget`` evaluations."""
        s = self.session
        joints = list(joints or s.robot_joints)
        ik_opt = replace(self.options.ik, max_evaluations=max(MIN_IK, int(budget)), restarts=40)
        bounds = {n: (q_from[n] - spread, q_from[n] + spread) for n in joints}
        weights = {n: 5.0 for n in s.base_joints if n in joints}
        r = solve_ik(s.world, s.body, joints, target, rng=self.rng,
                     seed={n: q_from[n] for n in joints}, seed_bounds=bounds, options=ik_opt,
                     weights=weights, n_solutions=n_solutions)
        if not r.success:
            return None
        return min(r.candidates, key=lambda q: sum(abs(q[n] - q_from[n]) for n in joints))

    def coarse_guide(self, q_from: Mapping[str, float], v_from: float, v_to: float, prepare,
                     joints: Sequence[str], *, budget: int, layer: float = 0.25):
        """Coarse closed-chain solutions every ``layer`` (object units) from ``v_from`` to ``v_to``,
        each the nearest collision-free IK solution to the previous one (:meth:`near_ik`), as a
        continuation ``guide_path``; None if a layer has none.

        Args:
            prepare: ``v -> IKTarget``: puts the object at value ``v`` and returns the chain's target.
        """
        t0 = Start.now(self.session.world.meter)
        n = max(1, int(math.ceil(abs(v_to - v_from) / layer - 1e-9)))
        q = dict(q_from)
        pts = []
        for k in range(1, n + 1):
            left = budget - t0.spent()
            if left <= MIN_IK:
                return None
            v = v_from + (v_to - v_from) * k / n
            tg = prepare(v)
            qn = self.near_ik(q, tg, budget=left / (n - k + 1) * 2, joints=joints)
            if qn is None:
                return None
            pts.append((v, {j: float(qn[j]) for j in joints}))
            q = {**q, **qn}
        return pts

    def operate_guide(self, jname: str, goal: float, joints: Sequence[str], budget: int):
        """Guide for a forward closed-chain continuation of the attached object
        (:meth:`coarse_guide` with the tip held at its pose); () if there is none."""
        s = self.session
        base = [n for n in s.base_joints if n in joints]
        if not self.options.guide_base or len(base) < 3 or budget <= MIN_SEARCH:
            return ()
        w, b = s.world, s.body
        saved = w.get_q(b)
        tip = s.vkc.tip_link
        xyz, quat = w.link_pose(b, tip)

        def prepare(v: float) -> IKTarget:
            w.set_q(b, {jname: v})
            return IKTarget(tip, xyz, quat)

        try:
            pts = self.coarse_guide(saved, saved[jname], goal, prepare, joints, budget=budget)
        finally:
            w.set_q(b, saved)
        return pts or ()

    def plan_guide(self, obj, jname: str, joints: Sequence[str]):
        """The :attr:`planned_paths` entry of ``obj`` (if any) as a continuation ``guide_path`` in
        VKC joint values: used when the path itself fails the re-check on the attached chain."""
        plan = self.planned_paths.get(obj.name)
        if plan is None:
            return ()
        rows, names = plan
        if list(names[:-1]) != list(joints):
            return ()
        e = self.session.joint_map.joints[jname]
        pts, last = [], None
        for row in rows[1:]:
            v = float(e.sign * row[-1] + e.offset)
            if last is None or abs(v - last) > 1e-6:
                pts.append((v, {n: float(x) for n, x in zip(joints, row[:-1])}))
                last = v
        if len(pts) >= 2 and (pts[-1][0] - pts[0][0]) * (pts[1][0] - pts[0][0]) < 0:
            return ()
        return pts

    def planned_operate(self, obj, goal_vkc: float, jname: str, joints: Sequence[str]):
        """The :attr:`planned_paths` entry of ``obj`` in VKC joints if it starts here, ends at
        ``goal_vkc`` and passes the attached-chain check (the entry is used up either way):
        ``(rows, names, (position error, angle error), tip link, tip pose)``, else None."""
        plan = self.planned_paths.pop(obj.name, None)
        if plan is None:
            return None
        rows, names = plan
        if list(names[:-1]) != list(joints):
            return None
        s = self.session
        e = s.joint_map.joints[jname]
        vkc_rows = rows.copy()
        vkc_rows[:, -1] = e.sign * rows[:, -1] + e.offset
        vkc_names = list(names[:-1]) + [jname]
        cur = s.vkc.q
        q_now = np.array([cur[n] for n in vkc_names])
        off = float(np.max(np.abs(vkc_rows[0] - q_now)))
        if off > 2e-3 or abs(vkc_rows[-1, -1] - goal_vkc) > 1e-6:
            return None
        if off > 1e-9:  # the reach stopped within its goal tolerance (trajopt: 1e-3) of the path's
            # start: begin at the state reached; the short first segment is checked with the rest
            vkc_rows = np.vstack([q_now, vkc_rows])
        return self._checked_on_chain(vkc_rows, vkc_names)

    def _checked_on_chain(self, vkc_rows: np.ndarray, vkc_names: list[str]):
        """``vkc_rows`` re-checked on the attached chain: collision-free motion between rows and
        the object's base held within the continuation's grasp tolerances; None if not."""
        s = self.session
        body = s.body
        tip = s.vkc.tip_link
        tip_pose = s.world.link_pose(body, tip)
        saved = s.world.get_q(body)
        try:
            for a, b in zip(vkc_rows[:-1], vkc_rows[1:]):
                if not s.world.check_motion(body, vkc_names, a, b):
                    return None
            pe, re = closure_errors(s.world, body, vkc_names, vkc_rows, tip, tip_pose)
        finally:
            s.world.set_q(body, saved)
        tol = self.options.continuation
        if pe > tol.grasp_pos_tol or re > tol.grasp_rot_tol:
            return None
        return vkc_rows, vkc_names, (pe, re), tip, tip_pose

    def operate(self, label: str, kind: str, obj, value: float, t0: Start,
                joints: Sequence[str]) -> ActionResult:
        """Closed-chain continuation of the held articulated ``obj`` to its joint ``value``.

        ``joints`` are the robot joints that move (the whole body for the VKC; the arm alone for
        the baseline). The :attr:`planned_paths` entry of ``obj`` is used when it passes the
        attached-chain check, else it guides the continuation. Sets the end state on success.
        """
        s = self.session
        jname, goal = s.vkc_value(obj.name, obj.joint, value)
        first_budget = max(MIN_SEARCH, self.left(t0))
        guide = self.plan_guide(obj, jname, joints)
        planned = self.planned_operate(obj, goal, jname, joints)
        if planned is not None:
            rows, names, err, tip, tip_pose = planned
            out = self.result(label, kind, names, rows, t0, planned_by="lookahead")
            out.max_grasp_error = err
            out.hold = ChainHold.at(tip, tip_pose)
            s.set_q(dict(zip(names, rows[-1])))
            return out
        tip = s.vkc.tip_link
        tip_pose = s.world.link_pose(s.body, tip)
        # the planned path (it failed the attached-chain re-check) or coarse IK solutions
        opt = self._continuation_options()
        opt = replace(opt, guide_path=guide or self.operate_guide(jname, goal, joints,
                                                                 int(0.2 * first_budget)))
        opt = replace(opt, max_evaluations=max(MIN_SEARCH, self.left(t0)))
        res = follow_object_joint(s.world, s.body, list(joints), jname, goal, tip, rng=self.rng,
                                  options=opt, tip_pose=tip_pose)
        if not res.success:
            out = self.fail(label, kind, res.reason, t0, continuation_time_s=res.time_s)
            out.reached = float(res.reached)
            return out
        out = self.result(label, kind, res.joint_names, res.path, t0,
                          continuation_time_s=res.time_s, ik_calls=res.ik_calls)
        out.max_grasp_error = res.max_grasp_error
        out.hold = ChainHold.at(tip, tip_pose)
        s.set_q(dict(zip(res.joint_names, res.path[-1])))
        return out

    def _continuation_options(self):
        """The continuation options with the base's motion cost (``base_weight``) and, unless
        given, alternative weightings (base 20 times dearer, 10 times cheaper) for recovery."""
        s = self.session
        opt = self.options.continuation
        w = dict(opt.weights)
        for n in s.base_joints:
            w.setdefault(n, self.options.base_weight)
        alt = opt.alt_weights or tuple(
            {**w, **{n: k * self.options.base_weight for n in s.base_joints}} for k in (20.0, 0.1))
        return replace(opt, weights=w, alt_weights=alt)


def rotation_angle(q1: Sequence[float], q2: Sequence[float]) -> float:
    """Angle (rad) between two orientations given as quaternions (x, y, z, w)."""
    r = quat_to_matrix(q1) @ quat_to_matrix(q2).T
    return float(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))
