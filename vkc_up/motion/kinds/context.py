"""The small context an action kind plans on: the session, the random generator, the options in
effect (budget included), the path-planner strategy and the typed hand-offs between actions.

:class:`ActionContext` is made afresh for every attempt of an action
(:meth:`~vkc_up.motion.actions.ActionRunner.execute`), so nothing one action sets up leaks into
the next except through :class:`~vkc_up.motion.kinds.handoff.Handoff`, whose entries are typed
and taken once. Its helpers are the steps every kind composes: the action's evaluations
(:meth:`start`, :meth:`left`), results (:meth:`result`, :meth:`fail`), targets
(:meth:`grasp_target`, :meth:`local_state`), seeding boxes, verified IK goals (:meth:`ik_search`,
:mod:`~vkc_up.motion.kinds.ik_goals`), and the strategy's two primitives, :meth:`plan_to` (a path
to one of several joint goals) and :meth:`operate` (a closed-chain motion of a held articulated
object to a joint value).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.base_seeds import gives_base_poses
from vkc_up.motion.budget import MIN_SEARCH, Start
from vkc_up.motion.ik import IKTarget
from vkc_up.motion.kinds import closed_chain
from vkc_up.motion.kinds.handoff import Handoff
from vkc_up.motion.kinds.ik_goals import IKGoals, IKQuery, search_goals
from vkc_up.motion.options import MotionOptions
from vkc_up.motion.results import ActionResult, ActionTimes, FailureCause, TrajOptFacts, arm_cost, base_cost, split_path
from vkc_up.motion.rrt import PathResult, plan_rrt_connect
from vkc_up.robots.layout import seed_radius

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.kinds.strategy import PathPlanner, ReachHint
    from vkc_up.motion.session import MotionSession


class ActionContext:
    """What one attempt of one action plans with (see the module docstring).

    Args:
        session: the scene.
        options: the :class:`MotionOptions` in effect (this attempt's budget and strictness).
        rng: the runner's random generator (one stream over the whole run: the seed decides it).
        planner: the path-planner strategy (:class:`~vkc_up.motion.kinds.strategy.PathPlanner`).
        handoff: what earlier actions handed on (:class:`~vkc_up.motion.kinds.handoff.Handoff`).
    """

    def __init__(self, session: MotionSession, options: MotionOptions, rng: np.random.Generator,
                 planner: PathPlanner, handoff: Handoff) -> None:
        self.session = session
        self.options = options
        self.rng = rng
        self.planner = planner
        self.handoff = handoff

    # ------------------------------------------------------------------ budget and results
    def start(self) -> Start:
        """A start of (a stage of) the action: its budget counts evaluations from here."""
        return Start.now(self.session.world.meter)

    def left(self, t0: Start) -> int:
        """Evaluations left of the action's budget (started at ``t0``); may be negative."""
        return self.options.budget.evaluations - t0.spent()

    def fail(self, label: str, kind: str, reason: str, t0: Start, *,
             cause: FailureCause = FailureCause.PATH_NOT_FOUND, strict: bool | None = None,
             **facts) -> ActionResult:
        """A failed result, or MotionError in strict mode (``strict`` overrides the options');
        ``facts``: further :class:`ActionResult` fields for the record (``times``, ``ik`` ...)."""
        if self.options.strict if strict is None else strict:
            raise MotionError(f"{label}: {reason}")
        return ActionResult(label, kind, False, reason, time_s=t0.seconds(), cause=cause,
                            evaluations=t0.spent(), **facts)

    def path_failure(self, label: str, kind: str, res: PathResult, t0: Start, *,
                     strict: bool | None = None, **facts) -> ActionResult:
        """The failed result of a path the strategy did not find (its cause, its reason)."""
        return self.fail(label, kind, res.reason, t0, cause=res.cause or FailureCause.PATH_NOT_FOUND,
                         strict=strict, **facts)

    def result(self, label: str, kind: str, names: Sequence[str], path: np.ndarray, t0: Start,
               **facts) -> ActionResult:
        """A successful result for a path over ``names`` (the other VKC joints at their values);
        ``facts``: further :class:`ActionResult` fields for the record (``times``, ``search`` ...)."""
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
                            time_s=t0.seconds(), evaluations=t0.spent(), **facts)

    @staticmethod
    def path_facts(res, ik_s: float = 0.0) -> dict:
        """The record fields a planned path gives its result (``ctx.result(..., **facts)``): the
        IK's time (``ik_s``) and the path's, and how trajopt made it (nothing for a sampled path)."""
        return {"times": ActionTimes(ik_s=ik_s, path_s=res.time_s), "trajopt": TrajOptFacts.of(res.extra)}

    # ------------------------------------------------------------------ targets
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
        """The base's search box: start and goals plus a margin; in a task that gives no base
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

    # ------------------------------------------------------------------ IK
    def ik_search(self, joints: Sequence[str], target: IKTarget, t0: Start, **kw) -> IKGoals:
        """Verified IK goals for ``target`` over ``joints``
        (:func:`~vkc_up.motion.kinds.ik_goals.search_goals`; keyword arguments as there); their
        :attr:`~vkc_up.motion.kinds.ik_goals.IKGoals.query` is what :meth:`plan_to` takes as
        ``target``."""
        return search_goals(self, joints, target, t0, **kw)

    def ik_goals(self, joints: Sequence[str], target: IKTarget, t0: Start,
                 **kw) -> tuple[list[dict[str, float]], str, float]:
        """:meth:`ik_search` as ``(goals, reason if none, IK time)`` (the look-ahead's form)."""
        r = self.ik_search(joints, target, t0, **kw)
        return r.goals, r.reason, r.time_s

    # ------------------------------------------------------------------ paths
    def rrt_connect(self, joints: Sequence[str], goals: Sequence[Mapping[str, float]], t0: Start,
                    bounds: Mapping[str, tuple[float, float]] | None = None,
                    cap: int | None = None) -> PathResult:
        """RRT-Connect from the current values to any of ``goals`` within the action's budget left
        (at most ``cap`` evaluations if given), whatever the strategy: the look-ahead's
        reachability check uses it (:class:`~vkc_up.motion.lookahead.LookaheadPlanner`)."""
        from dataclasses import replace

        s = self.session
        left = self.left(t0)
        if cap is not None:
            left = min(left, cap)
        rrt = replace(self.options.rrt, max_evaluations=max(MIN_SEARCH, int(left)))
        start = s.world.get_q(s.body, joints)
        return plan_rrt_connect(s.world, s.body, joints, start, list(goals), rng=self.rng,
                                bounds=bounds, options=rrt)

    def plan_to(self, joints: Sequence[str], goals: Sequence[Mapping[str, float]], t0: Start,
                bounds: Mapping[str, tuple[float, float]] | None = None, cap: int | None = None, *,
                target: IKQuery | None = None, hint: ReachHint | None = None) -> PathResult:
        """The strategy's path from the current values to one of ``goals`` (``target``: the IK
        search that found them, :attr:`IKGoals.query`, when they are its goals; ``hint``: a path
        the look-ahead planned for this very query already)."""
        return self.planner.plan_to(self, list(joints), goals, t0, bounds, cap, target=target, hint=hint)

    def operate(self, label: str, kind: str, obj, value: float, t0: Start,
                joints: Sequence[str]) -> ActionResult:
        """The strategy's closed-chain motion of the held articulated ``obj`` to its joint
        ``value`` over ``joints`` (the robot joints that move); sets the end state on success."""
        return self.planner.operate(self, label, kind, obj, value, t0, list(joints))

    def coarse_guide(self, q_from, v_from: float, v_to: float, prepare, joints: Sequence[str], *,
                     budget: int, layer: float = 0.25):
        """:func:`~vkc_up.motion.kinds.closed_chain.coarse_guide` (the look-ahead uses it)."""
        return closed_chain.coarse_guide(self, q_from, v_from, v_to, prepare, joints,
                                         budget=budget, layer=layer)
