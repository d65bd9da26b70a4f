"""From task plan to motion (paper Section IV-A, Fig. 3): each VKC action becomes a motion problem.

The action and the current scene state give the chain and the goal:

* ``goto-vkc(r, q1, q2)``: a joint-space goal (the named whole-body configuration ``q2`` of the task's
  robot configs) for the robot joints; RRT-Connect plans to it.
* ``pick-vkc(o, s, vkc)``: the chain's tip must reach the grasp pose of ``o``:
  ``world_T_ee = world_T_attach(o) * attach_T_ee`` (the spec's grasp). Whole-body IK on the VKC (base
  x, y, theta and arm together, seeds drawn around the object) gives several verified,
  collision-free goals; RRT-Connect plans to whichever it connects first; then ``o`` is attached at
  the achieved relative pose and the chain is rebuilt.
* ``place-vkc(o, s, vkc)`` for a **rigid** object: the held object's root (the chain's new tip) must
  reach the place pose ``s`` (with the free axes the place allows, e.g. yaw on a table); IK on the
  extended chain, RRT-Connect, then ``o`` is detached where it is.
* ``place-vkc(o, s, vkc)`` for an **articulated** object: the goal is the object joint value of ``s``
  (``f_task(q_T) = q_obj``, Eq. 4 with k = 1) and the closed chain must stay closed at every waypoint
  (Eq. 3): continuation along the object joint (:mod:`vkc_up.motion.articulated`).

The conventional encoding's actions (``move``, ``pick``, ``place``, ``open``, ``close``) are
instantiated by :mod:`vkc_up.motion.baseline` with the same IK and planners.

Every action returns an :class:`~vkc_up.motion.results.ActionResult`. Bad input (an object not in
the scene, placing an object the robot does not hold, unknown action or state) raises
:class:`~vkc_up.errors.MotionError` naming the action. A planning failure (no IK, timeout, start or
goal in collision, constraint violated) raises MotionError too when ``MotionOptions.strict`` is set,
otherwise it is returned as an unsuccessful result. The scene is changed only by a successful action.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from vkc_up.errors import MotionError
from vkc_up.motion.articulated import ContinuationOptions, follow_handle, follow_object_joint
from vkc_up.motion.ik import IKOptions, IKTarget, quat_to_matrix, solve_ik
from vkc_up.motion.results import ActionResult, arm_cost, base_cost, split_path
from vkc_up.motion.rrt import PathResult, RRTOptions, plan_rrt_connect
from vkc_up.motion.session import MotionSession

_FREE_AXIS = {"yaw": (0.0, 0.0, 1.0), "roll": (1.0, 0.0, 0.0), "pitch": (0.0, 1.0, 0.0)}


@dataclass
class MotionOptions:
    """Options of the action instantiation.

    Attributes:
        phase_budget_s: wall-time budget of one action (IK + search), s. The paper used 5 min for the
            reach and 50 s for the opening; 10 s is the default here.
        ik: IK options (tolerances 1 mm / 0.01 rad; restarts).
        ik_solutions: verified IK goals collected per pose goal (RRT-Connect takes them all).
        limit_margin: IK goals whose arm joints come closer than this to a limit (rad) ...
        min_manipulability: ... or whose arm manipulability ``sqrt(det(J J^T))`` is below this are
            used only after the others (they make poor starts for the next action).
        quality_share: share of the IK budget spent looking for goals that pass both tests
            before any verified goal is accepted.
        ik_share: largest share of the phase budget the IK may use.
        base_seed_radius: whole-body IK seeds put the base within this distance of the target (m).
        base_bounds_margin: the base's search box extends this far beyond start and goals (m).
        rrt: RRT-Connect options (its ``time_budget_s`` is replaced by what is left of the phase).
        continuation: closed-chain continuation options (its budget likewise).
        base_weight: IK motion cost of the base joints during continuation (arm joints cost 1):
            below 1 the base takes over more of the motion.
        lookahead: when a plan picks an articulated object's handle and the next action moves that
            object to a joint value, choose the pick goal from which that motion is feasible: sample
            whole-body grasps at the *goal* value and follow the closed chain back to the current
            value (the reversed path is kept, re-verified on the attached chain, and used by the
            place; the place falls back to forward continuation if the check fails).
        lookahead_goals: grasp configurations at the goal value tried by the look-ahead.
        lookahead_share: largest share of the pick's budget the look-ahead may use.
        lookahead_screen: (perturbations, escapes) of the look-ahead's first, quick pass over its
            grasps near the pre-sampled base (the continuation's full numbers resume the grasps
            that got furthest).
        lookahead_reach_s: a grasp the look-ahead follows forward is kept only if RRT-Connect
            reaches it from the start within this many seconds (0: not checked; reachable door
            grasps took 0.06-0.11 s, the unreachable never connect); the backward grasps are
            checked together and kept either way. RRT-Connect's path from the check is the pick's
            path for the RRT back-end.
        guide_base: guide the closed-chain continuations of the look-ahead and of the place
            (:class:`~vkc_up.motion.articulated.ContinuationOptions` ``guide_path``): in the
            look-ahead, grasps whose base is near the task's pre-sampled base pose for the current
            state, each followed to the goal value with the base guided straight towards a
            verified, collision-free closed-chain IK solution near the goal state's pre-sampled
            base; then grasps anywhere, guided through coarse closed-chain IK solutions every 0.25
            (:meth:`ActionRunner.coarse_guide`); then the unguided backward continuation. The
            place's forward continuation (when the look-ahead's path is not used) is guided
            through coarse solutions too. Without a guide the least-norm continuation moves the
            base only once the arm is stretched, and the door task's base never gets into the
            doorway (0/6 openings to 1.5 rad).
        strict: raise MotionError on a planning failure instead of returning it.
    """

    phase_budget_s: float = 10.0
    ik: IKOptions = field(default_factory=lambda: IKOptions(restarts=300))
    ik_solutions: int = 2
    ik_share: float = 0.3
    limit_margin: float = 0.3
    min_manipulability: float = 0.02
    quality_share: float = 0.2
    base_seed_radius: float = 1.3
    base_bounds_margin: float = 1.5
    rrt: RRTOptions = field(default_factory=lambda: RRTOptions(range=1.0))
    continuation: ContinuationOptions = field(default_factory=ContinuationOptions)
    base_weight: float = 0.5
    lookahead: bool = True
    lookahead_goals: int = 3
    lookahead_share: float = 0.6
    lookahead_screen: tuple[int, int] = (3, 1)
    lookahead_reach_s: float = 1.0
    guide_base: bool = True
    strict: bool = True


_ACTION = re.compile(r"^\s*\(?\s*([A-Za-z][\w\-]*)((?:\s+[^\s()]+)*)\s*\)?\s*$")


def parse_action(action: str) -> tuple[str, list[str]]:
    """``"(pick-vkc drawer0 drawer0_closed vkc)"`` -> ``("pick-vkc", ["drawer0", ...])``.

    Raises:
        MotionError: the text is not one PDDL action.
    """
    m = _ACTION.match(action or "")
    if not m:
        raise MotionError(f"cannot read action {action!r} (expected '(name arg1 arg2 ...)')")
    return m.group(1).lower(), m.group(2).split()


class ActionRunner:
    """Instantiates plan actions on a :class:`MotionSession` (see the module docstring).

    Args:
        session: the scene.
        options: :class:`MotionOptions`.
        seed: seed of the ``numpy.random.default_rng`` used for IK seeds and OMPL.
    """

    def __init__(self, session: MotionSession, options: MotionOptions | None = None,
                 seed: int = 0) -> None:
        self.session = session
        self.options = options or MotionOptions()
        self.rng = np.random.default_rng(seed)
        self.history: list[ActionResult] = []
        self._planned: dict[str, tuple[np.ndarray, list[str]]] = {}
        self._lookahead_plans: list[tuple[np.ndarray, list[str]]] = []
        #: the look-ahead's reachability check: (start, goals, RRT-Connect path), reused by
        #: :meth:`plan_to` when the pick plans from that start to those goals
        self._reach_hint: tuple[np.ndarray, list[dict[str, float]], PathResult] | None = None

    # ------------------------------------------------------------------ dispatch
    def execute(self, action: str, next_action: str | None = None) -> ActionResult:
        """Instantiate and plan one action; on success the scene moves to its end state.

        ``next_action`` (the plan's following action, if any) enables the pick look-ahead.
        """
        name, args = parse_action(action)
        label = f"({name} {' '.join(args)})"
        handlers = {"goto-vkc": self._goto, "place-vkc": self._place}
        if name == "pick-vkc":
            res = self._pick(label, args, next_action)
        elif name in handlers:
            res = handlers[name](label, args)
        else:
            from vkc_up.motion import baseline

            res = baseline.execute(self, label, name, args)
        self.history.append(res)
        return res

    def execute_plan(self, plan: Sequence[str]) -> list[ActionResult]:
        """Execute actions in order, stopping after the first failure (non-strict mode)."""
        out = []
        plan = list(plan)
        for i, a in enumerate(plan):
            r = self.execute(a, plan[i + 1] if i + 1 < len(plan) else None)
            out.append(r)
            if not r.success:
                break
        return out

    # ------------------------------------------------------------------ helpers
    def fail(self, label: str, kind: str, reason: str, t0: float, **details) -> ActionResult:
        """A failed result, or MotionError in strict mode."""
        if self.options.strict:
            raise MotionError(f"{label}: {reason}")
        return ActionResult(label, kind, False, reason, time_s=time.perf_counter() - t0,
                            details=details)

    def _arity(self, label: str, args: list[str], n: int, form: str) -> None:
        if len(args) != n:
            raise MotionError(f"{label}: expected {form}, got {len(args)} argument(s)")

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
        bx, by, byaw = self.session.base_joints
        return {bx: (xy[0] - r, xy[0] + r), by: (xy[1] - r, xy[1] + r), byaw: (-math.pi, math.pi)}

    def base_bounds(self, start: Mapping[str, float],
                    goals: Sequence[Mapping[str, float]]) -> dict[str, tuple[float, float]]:
        """The base's RRT search box: start and goals plus a margin."""
        m = self.options.base_bounds_margin
        out = {}
        for n in self.session.base_joints[:2]:
            vals = [start[n]] + [g[n] for g in goals]
            out[n] = (min(vals) - m, max(vals) + m)
        return out

    def ik_goals(self, joints: Sequence[str], target: IKTarget, t0: float, *,
                 seed_bounds: Mapping[str, tuple[float, float]] | None = None,
                 accept=None, budget: float | None = None,
                 quality: bool = True) -> tuple[list[dict[str, float]], str, float]:
        """Verified IK goals for ``target`` over ``joints``: good ones (away from limits and
        singularities) first, each group cheapest first (L1 from the current q)."""
        opt = self.options
        ik_opt = IKOptions(**{**opt.ik.__dict__})
        left = opt.phase_budget_s - (time.perf_counter() - t0)
        ik_opt.time_budget_s = max(0.05, min(opt.phase_budget_s * opt.ik_share if budget is None
                                             else budget, 0.6 * left))
        s = self.session
        cur = s.world.get_q(s.body, joints)
        base = [n for n in s.base_joints if n in joints]
        seed_filter = self._free_base_seed if base else None

        def good(q):
            m, w = self.candidate_quality(q, target.link)
            return m >= opt.limit_margin and w >= opt.min_manipulability and \
                (accept is None or accept(q))

        t_start = time.perf_counter()
        total = ik_opt.time_budget_s
        ik_opt.time_budget_s = total * opt.quality_share
        r = None
        if quality and opt.quality_share > 0:
            r = solve_ik(s.world, s.body, joints, target, rng=self.rng, seed_bounds=seed_bounds,
                         options=ik_opt, accept=good, n_solutions=opt.ik_solutions,
                         seed_filter=seed_filter)
        if r is None or not r.success:  # fall back to goals near limits / singularities
            ik_opt.time_budget_s = max(0.05, total - (time.perf_counter() - t_start))
            r = solve_ik(s.world, s.body, joints, target, rng=self.rng, seed_bounds=seed_bounds,
                         options=ik_opt, accept=accept, n_solutions=opt.ik_solutions,
                         seed_filter=seed_filter)
        r.time_s = time.perf_counter() - t_start
        if not r.success:
            return [], r.reason, r.time_s
        scored = [(self.candidate_quality(q, target.link), q) for q in r.candidates]
        good = [q for (m, w), q in scored if m >= opt.limit_margin and w >= opt.min_manipulability]
        rest = [q for (m, w), q in scored if not (m >= opt.limit_margin and w >= opt.min_manipulability)]

        def l1(q):
            return sum(abs(q[n] - cur[n]) for n in joints)

        return sorted(good, key=l1) + sorted(rest, key=l1), "", r.time_s

    def _free_base_seed(self, q: Mapping[str, float]) -> bool:
        """A whole-body IK seed is kept if the robot, at the seed's base and its current arm
        configuration, is collision-free (base seeds inside tables are redrawn)."""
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
        from vkc_up.motion.ik import _Jacobian

        s = self.session
        b = s.body
        saved = s.world.get_q(b)
        try:
            s.world.set_q(b, q)
            margin = min(min(v - b.limits[n][0], b.limits[n][1] - v)
                         for n, v in ((n, s.world.get_q(b, [n])[n]) for n in s.arm_joints))
            j = _Jacobian(s.world, b, b.link_index[link], s.arm_joints)()
            w = float(np.sqrt(max(np.linalg.det(j @ j.T), 0.0)))
        finally:
            s.world.set_q(b, saved)
        return margin, w

    def plan_to(self, joints: Sequence[str], goals: Sequence[Mapping[str, float]], t0: float,
                bounds: Mapping[str, tuple[float, float]] | None = None,
                time_cap: float | None = None) -> PathResult:
        """RRT-Connect from the current values to any of ``goals`` within the phase budget left
        (at most ``time_cap`` seconds if given)."""
        s = self.session
        hint, self._reach_hint = self._reach_hint, None
        if hint is not None:  # the look-ahead planned this very query already
            h_start, h_goals, h_res = hint
            q_now = s.world.get_q(s.body, joints)
            now = np.array([q_now[n] for n in joints])
            if list(joints) == list(h_res.joint_names) and np.array_equal(now, h_start) and \
                    [dict(g) for g in goals] == h_goals:
                return h_res
        left = self.options.phase_budget_s - (time.perf_counter() - t0)
        if time_cap is not None:
            left = min(left, time_cap)
        rrt = RRTOptions(**{**self.options.rrt.__dict__})
        rrt.time_budget_s = max(0.05, left)
        start = s.world.get_q(s.body, joints)
        return plan_rrt_connect(s.world, s.body, joints, start, list(goals), rng=self.rng,
                                bounds=bounds, options=rrt)

    def result(self, label: str, kind: str, names: Sequence[str], path: np.ndarray, t0: float,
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
                            time_s=time.perf_counter() - t0, details=details)

    # ------------------------------------------------------------------ goto-vkc
    def _goto(self, label: str, args: list[str]) -> ActionResult:
        t0 = time.perf_counter()
        self._arity(label, args, 3, "(goto-vkc r q1 q2)")
        s = self.session
        cfg = s.task.robot.configs.get(args[2])
        if cfg is None:
            raise MotionError(f"{label}: no robot configuration {args[2]!r} in task {s.task.name!r} "
                              f"(have {', '.join(s.task.robot.configs) or 'none'})")
        if any(s.object_spec(o).kind == "articulated" for o in s.vkc.attached):
            raise MotionError(f"{label}: the chain holds an articulated object; use place-vkc")
        goal = dict(zip(s.base_joints, (cfg.base.x, cfg.base.y, cfg.base.yaw)))
        goal.update({n: s.vkc.q[n] for n in s.arm_joints})
        goal.update(cfg.arm)
        joints = s.robot_joints
        res = self.plan_to(joints, [goal], t0, self.base_bounds(s.vkc.q, [goal]))
        if not res.success:
            return self.fail(label, "goto", res.reason, t0)
        out = self.result(label, "goto", joints, res.path, t0, rrt_time_s=res.time_s)
        s.set_q(dict(zip(joints, res.path[-1])))
        out.state_after = s.state()
        return out

    # ------------------------------------------------------------------ pick-vkc
    def _pick(self, label: str, args: list[str], next_action: str | None = None) -> ActionResult:
        t0 = time.perf_counter()
        self._arity(label, args, 3, "(pick-vkc o s vkc)")
        s = self.session
        obj = s.object_spec(args[0], label)
        if obj.grasp is None or not obj.graspable:
            raise MotionError(f"{label}: object {obj.name!r} is not graspable")
        if obj.name in s.vkc.attached:
            raise MotionError(f"{label}: object {obj.name!r} is already held")
        held = [o for o in s.vkc.attached if s.object_spec(o).kind != "tool"]
        if held:
            raise MotionError(f"{label}: the robot already holds {held[0]!r}")
        self._planned.pop(obj.name, None)
        acm_saved = s.allow_grasp(obj.name)
        try:
            goals = None
            t_la = 0.0
            if self.options.lookahead and obj.kind == "articulated" and next_action:
                goals = self._lookahead(obj, next_action, t0)
                t_la = time.perf_counter() - t0
            out = None
            if goals:
                left = self.options.phase_budget_s - (time.perf_counter() - t0)
                strict, self.options.strict = self.options.strict, False
                try:
                    out = self._reach(label, "pick", obj, t0, s.robot_joints, whole_body=True,
                                      goals=goals, time_cap=0.8 * left)
                finally:
                    self.options.strict = strict
                if out.success:  # keep the reversed path of the look-ahead goal reached
                    gi = out.details.get("goal_index", 0)
                    self._planned[obj.name] = self._lookahead_plans[gi]
                else:  # the look-ahead's grasps are out of reach: plain IK goals
                    self._planned.pop(obj.name, None)
                    out = None
            if out is None:
                out = self._reach(label, "pick", obj, t0, s.robot_joints, whole_body=True)
        except BaseException:
            s.restore_acm(acm_saved)
            raise
        out.details["lookahead_time_s"] = t_la
        out.details["lookahead_used"] = bool(goals)
        if not out.success:
            s.restore_acm(acm_saved)
            return out
        s.attach(obj.name)
        out.state_after = s.state()
        return out

    def _reach(self, label: str, kind: str, obj, t0: float, joints: Sequence[str], *,
               whole_body: bool, accept=None, goals=None,
               time_cap: float | None = None) -> ActionResult:
        """IK to the grasp pose of ``obj`` over ``joints``, then RRT-Connect; sets the end state.

        ``goals`` (verified grasp configurations, e.g. from the look-ahead) replace the IK."""
        s = self.session
        xyz, quat = self.grasp_target(obj)
        target = IKTarget(s.vkc.tip_link, xyz, quat)
        seeds = self.base_seed_bounds(xyz) if whole_body else None
        if goals:
            why, t_ik = "", 0.0
        else:
            goals, why, t_ik = self.ik_goals(joints, target, t0, seed_bounds=seeds, accept=accept)
        if not goals:
            return self.fail(label, kind, f"no IK for the grasp of {obj.name!r} at "
                             f"({xyz[0]:.2f}, {xyz[1]:.2f}, {xyz[2]:.2f}): {why}", t0, ik_time_s=t_ik)
        bounds = self.base_bounds(s.vkc.q, goals) if whole_body else None
        res = self.plan_to(joints, goals, t0, bounds, time_cap=time_cap)
        if not res.success:
            return self.fail(label, kind, res.reason, t0, ik_time_s=t_ik)
        out = self.result(label, kind, joints, res.path, t0, ik_time_s=t_ik,
                          rrt_time_s=res.time_s, ik_goals=len(goals),
                          states_checked=res.states_checked,
                          goal_index=int(res.extra.get("goal_index", 0)))
        s.set_q(dict(zip(joints, res.path[-1])))
        return out

    # ------------------------------------------------------------------ place-vkc
    def _place(self, label: str, args: list[str]) -> ActionResult:
        t0 = time.perf_counter()
        self._arity(label, args, 3, "(place-vkc o s vkc)")
        s = self.session
        obj = s.object_spec(args[0], label)
        if obj.name not in s.vkc.attached:
            raise MotionError(f"{label}: object {obj.name!r} is not held "
                              f"(held: {', '.join(s.vkc.attached) or 'nothing'})")
        if s.vkc.attached[-1] != obj.name:
            raise MotionError(f"{label}: object {obj.name!r} is held under "
                              f"{s.vkc.attached[-1]!r}; place that first")
        if obj.kind == "articulated":
            st = self.local_state(label, obj, args[1])
            out = self.operate(label, "place-articulated", obj, st.value, t0, s.robot_joints)
        else:
            out = self._place_rigid(label, obj, args[1], t0)
        if out.success:
            s.detach(obj.name)
            out.state_after = s.state()
        return out

    def _place_rigid(self, label: str, obj, place_name: str, t0: float) -> ActionResult:
        s = self.session
        try:
            place = s.task.place(place_name)
        except Exception:
            raise MotionError(f"{label}: no place {place_name!r} in task {s.task.name!r}") from None
        axes = [a for a in place.free_axes if a in _FREE_AXIS]
        if len(axes) > 1:
            raise MotionError(f"{label}: place {place_name!r} frees {axes}; only one free rotation "
                              "axis is supported")
        target = IKTarget(s.vkc.tip_link, place.pose.xyz, place.pose.quat,
                          free_axis=_FREE_AXIS[axes[0]] if axes else None)
        joints = s.robot_joints
        goals, why, t_ik = self.ik_goals(joints, target, t0,
                                         seed_bounds=self.base_seed_bounds(place.pose.xyz))
        if not goals:
            return self.fail(label, "place-rigid", f"no IK to put {obj.name!r} at {place_name!r}: "
                             f"{why}", t0, ik_time_s=t_ik)
        res = self.plan_to(joints, goals, t0, self.base_bounds(s.vkc.q, goals))
        if not res.success:
            return self.fail(label, "place-rigid", res.reason, t0, ik_time_s=t_ik)
        out = self.result(label, "place-rigid", joints, res.path, t0, ik_time_s=t_ik,
                          rrt_time_s=res.time_s)
        s.set_q(dict(zip(joints, res.path[-1])))
        return out

    def _lookahead(self, obj, next_action: str, t0: float) -> list[dict[str, float]] | None:
        """Grasp configurations from which the next action's object motion is feasible.

        Two ways, each giving grasp configurations with a closed-chain path to the goal value
        (object not attached, :func:`follow_handle`); the paths are kept for the place:

        1. *forward from the pre-sampled bases* (``guide_base``, when the task gives base poses
           for both states and the robot stands free at both): grasps with the base near the
           current state's base pose, drawn in batches; for each, a closed-chain IK solution at
           the goal value with the base near the goal state's base pose (a pair whose goal
           solution runs into an arm-joint limit is skipped), and the continuation from the
           grasp to the goal with the base guided straight towards it, first as a quick screen
           (``lookahead_screen``), then, if no grasp got through, resumed with the full recovery
           tries from where the three furthest stopped; a grasp that gets through must be
           reachable from the start (``lookahead_reach_s``);
        2. *backward*: whole-body grasps at the goal value, followed back to the current value
           (the reversed path is kept; the grasps get one reachability check together);
        3. *forward, coarse guide* (``guide_base``): whole-body grasps at the current value, each
           followed to the goal through coarse IK solutions every 0.25 (:meth:`coarse_guide`).

        Each continuation checks the robot and the object moving together between waypoints; the
        place re-verifies the path on the attached chain.
        """
        from vkc_up.kinematics import se3

        try:
            name, args = parse_action(next_action)
        except MotionError:
            return None
        if name != "place-vkc" or not args or args[0] != obj.name or len(args) < 2:
            return None
        try:
            goal = self.local_state(next_action, obj, args[1]).value
        except MotionError:
            return None
        s = self.session
        w, ob = s.world, s.world.body(obj.name)
        cur = w.get_q(ob, [obj.joint])[obj.joint]
        saved_robot = w.get_q(s.body)
        budget = self.options.phase_budget_s * self.options.lookahead_share
        grasp = se3.pose_to_matrix(obj.grasp.pose.xyz, obj.grasp.pose.quat)
        found: list[dict[str, float]] = []
        self._planned.pop(obj.name, None)
        self._lookahead_plans = []
        self._reach_hint = None

        def target_at(v: float) -> IKTarget:
            w.set_q(ob, {obj.joint: v})
            xyz, quat = self.grasp_target(obj)
            return IKTarget(s.ee_link, xyz, quat)

        def grasps(v: float, share: float) -> list[dict[str, float]]:
            tg = target_at(v)
            n_saved = self.options.ik_solutions
            self.options.ik_solutions = self.options.lookahead_goals
            try:
                out, _why, _t = self.ik_goals(s.robot_joints, tg, t0,
                                              seed_bounds=self.base_seed_bounds(tg.position),
                                              budget=budget * share, quality=False)
            finally:
                self.options.ik_solutions = n_saved
            return out[: self.options.lookahead_goals]

        def follow(q_from: dict[str, float], v_from: float, v_to: float, guide, screen=False):
            left = budget - (time.perf_counter() - t0)
            if left <= 0.1:
                return None
            w.set_q(s.body, q_from)
            w.set_q(ob, {obj.joint: v_from})
            opt = ContinuationOptions(**{**self.options.continuation.__dict__})
            opt.time_budget_s = left
            if screen:  # a quick first pass: give up early where the grasp's arm gets stuck
                opt.perturbations = min(opt.perturbations, self.options.lookahead_screen[0])
                opt.escapes = min(opt.escapes, self.options.lookahead_screen[1])
            opt.weights = {**dict(opt.weights), **{n: self.options.base_weight
                                                   for n in s.base_joints}}
            opt.guide_path = guide
            return follow_handle(w, s.body, s.robot_joints, ob, obj.joint, v_to, s.ee_link,
                                 obj.grasp.link, grasp, rng=self.rng, options=opt)

        def reachable(qs: Sequence[Mapping[str, float]]) -> bool:
            """RRT-Connect finds a path from the start to one of the grasps ``qs`` within a short
            cap (the path is kept for the pick). A grasp with the shoulder swung over to its other
            limit (door: shoulder lift 3.0-3.1 rad from -0.9) can open the door but had no path
            from the start in 15 s, and a pick that cannot reach its look-ahead grasp falls back
            to one from which the opening fails."""
            cap = self.options.lookahead_reach_s
            if cap <= 0:
                return True
            w.set_q(ob, {obj.joint: cur})
            w.set_q(s.body, saved_robot)
            goals_q = [{n: float(q[n]) for n in s.robot_joints} for q in qs]
            res = ActionRunner.plan_to(self, s.robot_joints, goals_q, t0,
                                       self.base_bounds(saved_robot, goals_q), time_cap=cap)
            if res.success:
                start = np.array([saved_robot[n] for n in s.robot_joints])
                self._reach_hint = (start, goals_q, res)
            return res.success

        def limit_blocked(q_from: Mapping[str, float], q_to: Mapping[str, float]) -> bool:
            """An arm joint ends within 0.2 rad of a limit it was not near at ``q_from``: the
            posture would have to pass the limit (door: 14 of 20 grasps; their goal IK, seeded
            with the grasp's arm, ends with the shoulder pan at 2.98-3.14 rad, and every one of
            them stops at 0.36 rad). Such pairs are skipped."""
            lim = s.body.limits
            for n in s.arm_joints:
                lo, hi = lim[n]
                m_to = min(q_to[n] - lo, hi - q_to[n])
                if m_to < 0.2 and m_to < min(q_from[n] - lo, hi - q_from[n]) - 0.1:
                    return True
            return False

        def spec_base(v: float):
            for st in obj.states:
                if st.base is not None and abs(st.value - v) < 1e-9:
                    return st.base
            return None

        def free_base(b, v: float) -> bool:
            """The robot at base pose ``b`` (arm as now) is collision-free with the object at ``v``."""
            try:
                w.set_q(ob, {obj.joint: v})
                w.set_q(s.body, dict(zip(s.base_joints, (b.x, b.y, b.yaw))))
                return not w.in_collision()
            finally:
                w.set_q(s.body, saved_robot)

        def near_base(tg: IKTarget, b, share: float, arm_from, n: int = 1):
            """Grasps with the base within 0.15 m / 0.2 rad of the spec's base pose ``b``, the first
            seeded with the arm of ``arm_from`` (the current arm where it has none)."""
            bj = s.base_joints
            seed = {**arm_from, **dict(zip(bj, (b.x, b.y, b.yaw)))}
            bounds = {bj[0]: (b.x - 0.15, b.x + 0.15), bj[1]: (b.y - 0.15, b.y + 0.15),
                      bj[2]: (b.yaw - 0.2, b.yaw + 0.2)}
            ik_opt = IKOptions(**{**self.options.ik.__dict__})
            ik_opt.time_budget_s = budget * share
            r = solve_ik(w, s.body, s.robot_joints, tg, rng=self.rng, seed=seed, seed_bounds=bounds,
                         options=ik_opt, weights={n: 20.0 for n in bj},
                         accept=lambda q: all(lo - 0.05 <= q[n] <= hi + 0.05
                                              for n, (lo, hi) in bounds.items()), n_solutions=n)
            return r.candidates

        try:
            b_cur, b_goal = spec_base(cur), spec_base(goal)
            if self.options.guide_base and b_cur is not None and b_goal is not None and \
                    free_base(b_cur, cur) and free_base(b_goal, goal):
                # the task's pre-sampled base poses of both states as seeds: a grasp near the
                # first, a goal configuration near the second, the base guided from one to the
                # other. Each grasp is first followed with few recovery tries (a screen); if none
                # gets to the goal, the ones that got furthest are resumed with all of them.
                # Whether a grasp can go on is mostly its arm posture's (door: an arm swung to
                # the far side stops at 0.36 rad, wrist against the wall; 14/20 grasps), and a
                # full try of a stuck grasp costs 0.4-1.8 s against 0.15-0.35 s for the screen
                partial = []
                first = True
                while not found and time.perf_counter() - t0 < 0.6 * budget:
                    batch = near_base(target_at(cur), b_cur, 0.08, saved_robot if first else {}, n=6)
                    first = False
                    if not batch:
                        break
                    for q_closed in batch:
                        if time.perf_counter() - t0 > 0.6 * budget:
                            break
                        w.set_q(s.body, saved_robot)
                        q_goal = near_base(target_at(goal), b_goal, 0.03, q_closed)
                        if not q_goal:
                            continue
                        if limit_blocked(q_closed, q_goal[0]):
                            continue
                        guide = [(goal, {n: float(q_goal[0][n]) for n in s.base_joints})]
                        res = follow(q_closed, cur, goal, guide, screen=True)
                        if res is None:
                            break
                        if res.success:
                            if reachable([q_closed]):
                                found.append(q_closed)
                                self._lookahead_plans.append((res.path.copy(), list(res.joint_names)))
                                break
                            continue
                        if len(res.path) >= 2:
                            partial.append((abs(res.reached - cur), q_closed, res, guide))
                for _prog, q_closed, res, guide in sorted(partial, key=lambda p: -p[0])[:3]:
                    if found or time.perf_counter() - t0 > 0.75 * budget:
                        break
                    if not reachable([q_closed]):
                        continue
                    end = res.path[-1]
                    rest = follow(dict(zip(s.robot_joints, map(float, end[:-1]))), float(end[-1]),
                                  goal, guide)
                    if rest is not None and rest.success:
                        found.append(q_closed)
                        rows = np.vstack([res.path, rest.path[1:]])
                        self._lookahead_plans.append((rows, list(res.joint_names)))
            if not found:  # grasps at the goal value, followed back
                w.set_q(s.body, saved_robot)
                for q_open in grasps(goal, 0.6):
                    res = follow(q_open, goal, cur, ())
                    if res is None:
                        break
                    if res.success:
                        rows = res.path[::-1].copy()
                        found.append(dict(zip(s.robot_joints, rows[0][:-1])))
                        self._lookahead_plans.append((rows, list(res.joint_names)))
                if found:  # one check for all of them, for its path (kept even if it fails:
                    # on the drawer a reachable set took up to 0.54 s, and dropping it lost the
                    # opening)
                    reachable(found)
            if self.options.guide_base and not found:  # grasps here, coarse IK guide forward
                for q_closed in grasps(cur, 0.25):
                    if time.perf_counter() - t0 > budget:
                        break
                    w.set_q(s.body, saved_robot)
                    pts = self.coarse_guide(q_closed, cur, goal, target_at, s.robot_joints,
                                            budget=0.25 * budget)
                    if pts is None:
                        continue
                    res = follow(q_closed, cur, goal, pts)
                    if res is not None and res.success and reachable([q_closed]):
                        found.append(q_closed)
                        self._lookahead_plans.append((res.path.copy(), list(res.joint_names)))
                        break
        finally:
            w.set_q(ob, {obj.joint: cur})
            w.set_q(s.body, saved_robot)
        return found or None

    def near_ik(self, q_from: Mapping[str, float], target: IKTarget, *, budget: float,
                spread: float = 0.4, joints: Sequence[str] | None = None,
                n_solutions: int = 3) -> dict[str, float] | None:
        """A verified, collision-free IK solution for ``target`` near ``q_from``: seeded at it first,
        then at random within ``spread`` (m / rad) of it; the base is dear (5 times an arm joint),
        so a seed's base stays where it was drawn and the arm does the reaching; of up to
        ``n_solutions`` found, the nearest (L1); None if none within ``budget`` s."""
        s = self.session
        joints = list(joints or s.robot_joints)
        ik_opt = IKOptions(**{**self.options.ik.__dict__})
        ik_opt.time_budget_s = max(0.02, budget)
        ik_opt.restarts = 40
        bounds = {n: (q_from[n] - spread, q_from[n] + spread) for n in joints}
        weights = {n: 5.0 for n in s.base_joints if n in joints}
        r = solve_ik(s.world, s.body, joints, target, rng=self.rng,
                     seed={n: q_from[n] for n in joints}, seed_bounds=bounds, options=ik_opt,
                     weights=weights, n_solutions=n_solutions)
        if not r.success:
            return None
        return min(r.candidates, key=lambda q: sum(abs(q[n] - q_from[n]) for n in joints))

    def coarse_guide(self, q_from: Mapping[str, float], v_from: float, v_to: float, prepare,
                     joints: Sequence[str], *, budget: float, layer: float = 0.25):
        """Coarse closed-chain solutions every ``layer`` (object units) from ``v_from`` to ``v_to``,
        each the nearest collision-free IK solution to the previous one (:meth:`near_ik`), as a
        continuation ``guide_path``; None if a layer has none.

        Args:
            prepare: ``v -> IKTarget``: puts the object at value ``v`` and returns the chain's target.
        """
        t0 = time.perf_counter()
        n = max(1, int(math.ceil(abs(v_to - v_from) / layer - 1e-9)))
        q = dict(q_from)
        pts = []
        for k in range(1, n + 1):
            left = budget - (time.perf_counter() - t0)
            if left <= 0.02:
                return None
            v = v_from + (v_to - v_from) * k / n
            tg = prepare(v)
            qn = self.near_ik(q, tg, budget=left / (n - k + 1) * 2, joints=joints)
            if qn is None:
                return None
            pts.append((v, {j: float(qn[j]) for j in joints}))
            q = {**q, **qn}
        return pts

    def _operate_guide(self, jname: str, goal: float, joints: Sequence[str], budget: float):
        """Guide for a forward closed-chain continuation of the attached object
        (:meth:`coarse_guide` with the tip held at its pose); () if there is none."""
        s = self.session
        base = [n for n in s.base_joints if n in joints]
        if not self.options.guide_base or len(base) < 3 or budget <= 0.05:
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

    def _plan_guide(self, obj, jname: str, joints: Sequence[str]):
        """The look-ahead's path for ``obj`` (if any) as a continuation ``guide_path`` in VKC
        joint values: used when the path itself fails the re-check on the attached chain."""
        plan = self._planned.get(obj.name)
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

    def _planned_operate(self, obj, goal_vkc: float, jname: str, joints: Sequence[str]):
        """The look-ahead's path in VKC joints if it starts here and passes the attached-chain check."""
        from vkc_up.motion.articulated import closure_errors

        plan = self._planned.pop(obj.name, None)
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

    def operate(self, label: str, kind: str, obj, value: float, t0: float,
                joints: Sequence[str]) -> ActionResult:
        """Closed-chain continuation of the held articulated ``obj`` to its joint ``value``.

        ``joints`` are the robot joints that move (the whole body for the VKC; the arm alone for
        the baseline). Sets the end state on success.
        """
        s = self.session
        jname, goal = s.vkc_value(obj.name, obj.joint, value)
        opt = ContinuationOptions(**{**self.options.continuation.__dict__})
        opt.time_budget_s = max(0.05, self.options.phase_budget_s - (time.perf_counter() - t0))
        w = dict(opt.weights)
        for n in s.base_joints:
            w.setdefault(n, self.options.base_weight)
        opt.weights = w
        if not opt.alt_weights:
            opt.alt_weights = tuple({**w, **{n: k * self.options.base_weight for n in s.base_joints}}
                                    for k in (20.0, 0.1))
        guide = self._plan_guide(obj, jname, joints)
        planned = self._planned_operate(obj, goal, jname, joints)
        if planned is not None:
            rows, names, err, tip, tip_pose = planned
            out = self.result(label, kind, names, rows, t0, planned_by="lookahead")
            out.max_grasp_error = err
            out.details["tip_link"] = tip
            out.details["tip_pose"] = [list(map(float, tip_pose[0])), list(map(float, tip_pose[1]))]
            s.set_q(dict(zip(names, rows[-1])))
            return out
        tip = s.vkc.tip_link
        tip_pose = s.world.link_pose(s.body, tip)
        # the look-ahead's path (it failed the attached-chain re-check) or coarse IK solutions
        opt.guide_path = guide or self._operate_guide(jname, goal, joints, 0.2 * opt.time_budget_s)
        opt.time_budget_s = max(0.05, self.options.phase_budget_s - (time.perf_counter() - t0))
        res = follow_object_joint(s.world, s.body, list(joints), jname, goal, tip, rng=self.rng,
                                  options=opt, tip_pose=tip_pose)
        if not res.success:
            return self.fail(label, kind, res.reason, t0, reached=res.reached,
                             continuation_time_s=res.time_s)
        out = self.result(label, kind, res.joint_names, res.path, t0,
                          continuation_time_s=res.time_s, ik_calls=res.ik_calls)
        out.max_grasp_error = res.max_grasp_error
        out.details["tip_link"] = tip
        out.details["tip_pose"] = [list(map(float, tip_pose[0])), list(map(float, tip_pose[1]))]
        s.set_q(dict(zip(res.joint_names, res.path[-1])))
        return out


def rotation_angle(q1: Sequence[float], q2: Sequence[float]) -> float:
    """Angle (rad) between two orientations given as quaternions (x, y, z, w)."""
    r = quat_to_matrix(q1) @ quat_to_matrix(q2).T
    return float(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))
