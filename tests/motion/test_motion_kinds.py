"""Tests of the action kinds (vkc_up.motion.kinds): every domain action has its kind, and a new
kind is one module, discovered by the default registry and run by the pipeline like the others
(here a kind of two stages, each timed and replayed on its own)."""

from __future__ import annotations

import dataclasses
import textwrap

import pytest

import vkc_up.motion.kinds as kinds_pkg
from vkc_up.domains import ENCODINGS, build_model
from vkc_up.motion.kinds import default_kinds
from vkc_up.motion.session import MotionSession
from vkc_up.planners.result import PlanResult
from vkc_up.scene.generators import arena, door
from vkc_up.scene.spec import BasePose, RobotConfig

#: the whole new kind: a module of its own (``KINDS`` lists it), nothing else edited
NEW_KIND = textwrap.dedent('''
    """``(goto-staged r q1 q2)``: the base to ``q2``'s base pose (the arm as it is), then the arm to
    ``q2``'s arm values (the base where it stopped): two stages of one action."""

    from vkc_up.motion.kinds.base import Kind
    from vkc_up.motion.kinds.stages import Stage, run_stages


    def _to(joints, goal):
        def plan(ctx, t0):
            s = ctx.session
            start = s.vkc.q
            bounds = ctx.base_bounds(start, [goal]) if s.base_joints[0] in joints else None
            res = ctx.plan_to(joints, [goal], t0, bounds)
            if not res.success:
                return ctx.path_failure("(goto-staged)", "goto-staged", res, t0)
            out = ctx.result("(goto-staged)", "goto-staged", joints, res.path, t0)
            s.set_q(dict(zip(joints, res.path[-1])))
            out.state_after = s.state()
            return out
        return plan


    class GotoStaged(Kind):
        name, arity, form = "goto-staged", 3, "(goto-staged r q1 q2)"

        def plan(self, ctx, label, args, next_call):
            s = ctx.session
            cfg = s.task.robot.configs[args[2]]
            base = dict(zip(s.base_joints, (cfg.base.x, cfg.base.y, cfg.base.yaw)))
            arm = {**{n: s.vkc.q[n] for n in s.arm_joints}, **cfg.arm}
            return run_stages(ctx, label, "goto-staged", [
                Stage("drive", _to(list(s.base_joints), base)),
                Stage("arm", _to(list(s.arm_joints), arm)),
            ], ctx.start())


    KINDS = (GotoStaged,)
''')


def test_every_domain_action_has_a_kind_of_its_arity():
    """Read off the schemas both encodings write (the arena with a named configuration uses every
    feature: tools, an articulated container, ``goto-vkc``), so a schema without a kind fails here."""
    task = arena()
    task = dataclasses.replace(task, robot=dataclasses.replace(
        task.robot, configs={"mid": RobotConfig(BasePose(0.5, 0.5, 0.0), {})}))
    schemas = {(a.name, len(a.parameters)) for enc in ENCODINGS for a in build_model(task, enc).actions}
    assert {n for n, _ in schemas} == {"pick-vkc", "place-vkc", "goto-vkc", "move", "pick", "place",
                                       "open", "close"}
    reg = default_kinds()
    for name, arity in schemas:
        ks = reg.kinds(name)
        assert ks, name
        assert all(k.arity == arity for k in ks), name


@pytest.fixture
def new_kind_module(tmp_path, monkeypatch):
    """``goto_staged.py`` in a folder added to the kinds package's path: the real discovery (and
    so the pipeline's default registry) finds it as ``vkc_up.motion.kinds.goto_staged``."""
    (tmp_path / "goto_staged.py").write_text(NEW_KIND)
    monkeypatch.setattr(kinds_pkg, "__path__", [*kinds_pkg.__path__, str(tmp_path)])
    monkeypatch.delitem(__import__("sys").modules, "vkc_up.motion.kinds.goto_staged", raising=False)
    yield
    __import__("sys").modules.pop("vkc_up.motion.kinds.goto_staged", None)


@pytest.mark.slow
def test_a_new_kind_is_one_module_and_runs_through_the_pipeline(new_kind_module, tmp_path):
    from vkc_up.pipeline import PipelineOptions
    from vkc_up.pipeline.execution import execute
    from vkc_up.pipeline.preparation import Prepared

    assert "goto-staged" in default_kinds().names()
    task = door()
    with MotionSession(task) as probe:
        pan = probe.arm_joints[0]
        arm_goal = {pan: float(probe.vkc.q[pan]) + 0.6}
    robot = dataclasses.replace(task.robot, configs={"mid": RobotConfig(BasePose(2.5, -1.0, 0.5), arm_goal)})
    task = dataclasses.replace(task, robot=robot)
    action = "(goto-staged vkc start mid)"
    opts = PipelineOptions().with_overrides(render=False)
    (tmp_path / "run").mkdir()  # as prepare() leaves it
    prep = Prepared(task, opts, PlanResult("solved", "by hand", "vkc", [action]), tmp_path / "run", 0.0)
    run = execute(prep)
    assert run.success, run.reason
    (rec,) = run.actions
    assert rec.kind == "goto-staged" and rec.status == "ok" and rec.replay_collisions == 0
    assert len(run.segments) == 2  # each stage timed and replayed on its own
    assert run.end_state.base == pytest.approx((2.5, -1.0, 0.5), abs=1e-3)
    assert run.end_state.arm[pan] == pytest.approx(arm_goal[pan], abs=1e-3)
    assert rec.duration_s == pytest.approx(sum(seg.trajectory.duration for seg in run.segments))
    lines = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[1:]
    assert {ln.split(",")[1] for ln in lines} == {"0", "1"}  # two segments in the outputs
    assert all(ln.split(",")[2] == action for ln in lines)


def test_a_failed_stage_rolls_the_action_back_and_names_the_stage(new_kind_module):
    from vkc_up.motion.actions import ActionRunner, MotionOptions
    from vkc_up.motion.results import FailureCause

    task = door()
    with MotionSession(task) as probe:
        pan = probe.arm_joints[0]
        lo, hi = probe.body.limits[pan]
    # the base stage is free, the arm's goal lies beyond its joint limit
    robot = dataclasses.replace(task.robot, configs={
        "bad": RobotConfig(BasePose(2.5, -1.0, 0.5), {pan: hi + 1.0})})
    with MotionSession(dataclasses.replace(task, robot=robot)) as s:
        before = s.state()
        runner = ActionRunner(s, MotionOptions(strict=False), seed=0)
        res = runner.execute("(goto-staged vkc start bad)")
        assert not res.success and res.reason.startswith("arm: ")
        assert res.cause is FailureCause.BAD_INPUT
        assert s.state().base == pytest.approx(before.base)  # the drive was rolled back
