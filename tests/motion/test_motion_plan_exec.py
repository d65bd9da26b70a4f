"""Tests of the action layer's dispatch (vkc_up.motion.registry) and plan execution
(vkc_up.motion.plan_exec): kinds by name, tool use from ``execute``, retries and their limits."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import vkc_up
from vkc_up.motion.budget import MotionBudget
from vkc_up.scene.generators import drawer
from vkc_up.errors import MotionError
from vkc_up.motion.actions import ActionRunner, MotionOptions
from vkc_up.motion.ik import quat_to_matrix
from vkc_up.motion.kinds.base import Kind
from vkc_up.motion.kinds.push import PushedPlaceVkc
from vkc_up.motion.registry import KindRegistry
from vkc_up.plan_text import ActionCall
from vkc_up.motion.results import FailureCause
from vkc_up.motion.rrt import RRTOptions
from vkc_up.motion.session import MotionSession
from vkc_up.motion.world import WorldOptions
from vkc_up.scene.spec import Pose


def _kind(action: str, plan=None, *, special=None, replans: bool = False) -> Kind:
    """A kind of action ``action`` running ``plan(ctx, label, args, next_call)``; ``special``: its
    condition ``(args) -> bool``."""

    attrs = {"name": action, "arity": 1, "form": f"({action} x)",
             "replans_when_next_fails": replans,
             "plan": lambda self, ctx, label, args, nxt: plan(ctx, label, args, nxt)}
    if special is not None:
        attrs["applies"] = lambda self, session, call, nxt: special(call.args)
    return type(f"Kind_{action}", (Kind,), attrs)()


def test_unknown_action_names_it_and_the_known_ones():
    reg = KindRegistry()
    reg.register(_kind("wave"))
    with pytest.raises(MotionError, match=r"\(fly drawer0\): unknown action 'fly' \(known: wave\)"):
        reg.resolve(None, ActionCall.parse("(fly drawer0)"))


def test_a_special_case_runs_before_the_general_kind_whatever_the_order():
    reg = KindRegistry()
    general = reg.register(_kind("place"))
    special = reg.register(_kind("place", special=lambda args: args[0] == "cube"))
    assert reg.resolve(None, ActionCall.parse("(place cube)")) is special
    assert reg.resolve(None, ActionCall.parse("(place stick)")) is general


def test_execute_dispatches_through_the_runners_registry():
    """A registry of one's own: execute runs its kind with the options of the call in effect,
    records the result, and does not know the default actions."""
    seen = {}

    def hold(ctx, label, args, next_call):
        seen["budget"], seen["next"] = ctx.options.budget.evaluations, next_call
        s = ctx.session
        row = np.array([[s.vkc.q[n] for n in s.robot_joints]])
        return ctx.result(label, "hold", s.robot_joints, row, ctx.start())

    reg = KindRegistry()
    reg.register(_kind("hold", hold))
    with MotionSession(drawer()) as s:
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=24_000)), kinds=reg)
        res = runner.execute("(hold vkc)", "(hold vkc)", evaluations=42_000)
        assert res.success and res.kind == "hold" and runner.history == [res]
        assert seen == {"budget": 42_000, "next": ActionCall("hold", ("vkc",))}
        assert runner.options.budget.evaluations == 24_000  # the call's budget did not leak
        with pytest.raises(MotionError, match="unknown action 'pick-vkc'"):
            runner.execute("(pick-vkc drawer0 drawer0_closed vkc)")
        with pytest.raises(MotionError, match=r"\(hold\): expected \(hold x\), got 0 argument"):
            runner.execute("(hold)")


def test_bad_input_is_one_failed_step_and_not_retried():
    with MotionSession(drawer()) as s:
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=30_000)))
        run = runner.execute_plan(["(place-vkc drawer0 drawer0_opened vkc)",
                                   "(pick-vkc drawer0 drawer0_closed vkc)"])
        assert not run.success and len(run) == 1
        step = run.steps[0]
        assert step.attempts == 1 and "'drawer0' is not held" in step.reason
        assert not step.result.success and step.result.reason == step.reason
        assert step.result.cause is FailureCause.BAD_INPUT


@pytest.mark.slow
def test_a_failing_action_gets_every_attempt():
    task = drawer()
    d = task.objects[0]
    task = dataclasses.replace(task, objects=(
        dataclasses.replace(d, pose=Pose((4.0, 2.5, 5.0), d.pose.quat)),))  # grasp 5 m up
    with MotionSession(task) as s:
        budget = MotionBudget(evaluations=6_000, attempts=3, growth=1.0)
        runner = ActionRunner(s, MotionOptions(budget=budget, lookahead=False))
        run = runner.execute_plan(["(pick-vkc drawer0 drawer0_closed vkc)"])
        assert not run.success and run.steps[0].attempts == 3
        # the pick is staged: its first stage, the free motion to a pre-grasp, finds no IK for the
        # grasp 5 m up (the reason names the stage, then the object and the grasp position)
        reason = run.steps[0].reason
        assert re.match(r"pre-grasp: 'drawer0': no IK for the grasp at \([-\d.]+, [-\d.]+, 5\.\d+\)", reason), reason
        assert run.steps[0].result.cause is FailureCause.IK_UNREACHABLE
        assert [st.stage for st in run.steps[0].result.tried] == ["pre-grasp"]
        assert len(runner.history) == 3 and s.vkc.attached == []


@pytest.mark.slow
def test_execute_plan_pushes_the_cube_through_the_stick():
    """The arena plan's first three actions: the stick picked, the cube picked through it, and the
    cube's place run by the tool-use push handler from execute_plan (as in the pipeline): it ends
    on the floor at loc_on_ground, upright, the stick still held."""
    task = vkc_up.get_task("arena")
    plan = vkc_up.plan(task).plan[:3]
    assert plan[2].startswith("(place-vkc marker0 ")
    opts = MotionOptions(budget=MotionBudget(evaluations=360_000), rrt=RRTOptions(range=1.0, max_checks=200_000))
    with MotionSession(task, world_options=WorldOptions(margin=-1e-6)) as s:
        runner = ActionRunner(s, opts, seed=0)
        kinds = []

        def on_step(step):  # which kind the next place goes to, in the state it runs in
            kinds.append(runner.kind_for(plan[2]))

        run = runner.execute_plan(plan, on_step=on_step)
        assert run.success, [st.reason for st in run.steps]
        assert [r.kind for r in run] == ["pick", "pick", "place-pushed"]
        assert isinstance(kinds[1], PushedPlaceVkc)  # once the cube hangs from the stick
        assert not isinstance(kinds[0], PushedPlaceVkc)
        push = run[2]
        assert push.push.pushed_steps > 0 and push.push.distance_m > 2.0
        assert s.vkc.attached == ["stick0"]
        (x, y, z), quat = s.state().object_poses["marker0"]
        goal = task.place("loc_on_ground").pose.xyz
        assert abs(x - goal[0]) < 2e-3 and abs(y - goal[1]) < 2e-3 and abs(z - 0.1) < 5e-3
        assert quat_to_matrix(quat)[2, 2] > np.cos(0.02)


def _counting_registry(fail_uses: int, log: list):
    """``grab`` (a pick that holds nothing: the robot stays put; re-planned when the next action
    fails) and ``use``, which fails its first ``fail_uses`` calls; both log (action, phase budget
    in effect)."""

    def stay(ctx, label, kind):
        s = ctx.session
        out = ctx.result(label, kind, s.robot_joints,
                         np.array([[s.vkc.q[n] for n in s.robot_joints]]), ctx.start())
        out.state_after = s.state()
        return out

    def grab(ctx, label, args, nxt):
        log.append(("grab", ctx.options.budget.evaluations))
        return stay(ctx, label, "grab")

    def use(ctx, label, args, nxt):
        log.append(("use", ctx.options.budget.evaluations))
        if sum(1 for a, _ in log if a == "use") <= fail_uses:
            return ctx.fail(label, "use", "not from this grasp", ctx.start())
        return stay(ctx, label, "use")

    reg = KindRegistry()
    reg.register(_kind("grab", grab, replans=True))
    reg.register(_kind("use", use))
    return reg


def test_retries_grow_the_budget_and_a_failure_after_a_pick_replans_it():
    log: list = []
    with MotionSession(drawer()) as s:
        budget = MotionBudget(evaluations=12_000, attempts=2, growth=1.5, backtracks=2)
        runner = ActionRunner(s, MotionOptions(budget=budget, strict=False),
                              kinds=_counting_registry(2, log))
        run = runner.execute_plan(["(grab x)", "(use x)"])
        assert run.success
        assert log == [("grab", 12_000), ("use", 12_000), ("use", 18_000),  # two tries, the second larger
                       ("grab", 12_000),  # the pick re-planned, one try at the base budget
                       ("use", 12_000)]
        grab, use = run.steps
        assert (grab.attempts, use.attempts, use.backtracks) == (2, 3, 1)
        assert run[0] is runner.history[3]  # the plan keeps the re-planned pick
        assert runner.options.budget.evaluations == 12_000


def test_backtracking_stops_after_its_limit():
    log: list = []
    with MotionSession(drawer()) as s:
        budget = MotionBudget(evaluations=12_000, attempts=1, backtracks=2)
        runner = ActionRunner(s, MotionOptions(budget=budget, strict=False),
                              kinds=_counting_registry(99, log))
        run = runner.execute_plan(["(grab x)", "(use x)"])
        assert not run.success and len(run) == 2
        assert run.steps[1].backtracks == 2 and run.steps[1].attempts == 3
        assert run.steps[1].reason == "not from this grasp"
        assert [a for a, _ in log] == ["grab", "use", "grab", "use", "grab", "use"]


@pytest.mark.slow
def test_a_seeded_plan_with_budget_to_spare_is_reproducible():
    """With budgets no search runs out of, the IK restarts and RRT-Connect's first solution end
    every search, so the same seed gives the same paths whatever the machine's load."""
    plan = ["(pick-vkc drawer0 drawer0_closed vkc)", "(place-vkc drawer0 drawer0_opened vkc)"]
    paths = []
    for _ in range(2):
        with MotionSession(drawer()) as s:
            runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=720_000)), seed=4)
            run = runner.execute_plan(plan)
            assert run.success, [st.reason for st in run.steps]
            paths.append([r.path for r in run])
    assert all(np.array_equal(a, b) for a, b in zip(*paths))


@pytest.mark.slow
def test_a_re_planned_pick_finds_the_object_where_it_was_not_where_the_lift_left_it(task_files):
    from vkc_up.scene.spec import TaskSpec

    task = TaskSpec.from_dict(task_files.unreachable_place())  # the place fails, the pick is re-planned
    with MotionSession(task) as s:
        start = s.vkc.object_pose("ball_1")[:3, 3].copy()
        runner = ActionRunner(s, MotionOptions(budget=MotionBudget(evaluations=10_000, attempts=1, backtracks=2),
                                               strict=False))
        run = runner.execute_plan(["(pick-vkc ball_1 table_1 vkc)", "(place-vkc ball_1 table_2 vkc)"])
        assert not run.success and run.steps[1].backtracks == 2
        picks = [r for r in runner.history if r.action.startswith("(pick") and r.success]
        assert len(picks) == 3  # the first and two re-planned
        for pick in picks:  # each grasps the ball on the table and ends lifting it
            grasped = next(st for st in pick.stages if st.stage == "approach").state_after
            assert np.allclose(grasped.object_poses["ball_1"][0], start, atol=1e-6)
            assert pick.stages[-1].stage == "lift"
