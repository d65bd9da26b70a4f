"""The look-ahead's coarse-guide strategy draws grasps in batches while its budget lasts
(:meth:`vkc_up.motion.lookahead.LookaheadPlanner.forward_coarse_guide`)."""

from __future__ import annotations

from vkc_up.motion.actions import MotionOptions
from vkc_up.motion.budget import MotionBudget
from vkc_up.motion.lookahead import COARSE_BATCHES, LookaheadPlanner
from vkc_up.motion.session import MotionSession
from vkc_up.motion.trajopt.backend import make_runner
from vkc_up.scene.generators import drawer

def _planner(s, stuck: int):
    """A look-ahead on the drawer whose first ``stuck`` coarse guides find no layer solution (as
    the PR2's do at the door from behind its wall); the calls' count and the grasp batches drawn."""
    runner = make_runner(s, "rrt", MotionOptions(budget=MotionBudget(evaluations=60_000)), seed=0)
    ctx = runner.context()
    calls = {"guides": 0, "batches": 0}
    guide, ik_goals = ctx.coarse_guide, ctx.ik_goals

    def coarse_guide(*a, **k):
        calls["guides"] += 1
        return None if calls["guides"] <= stuck else guide(*a, **k)

    def counted(*a, **k):  # the strategy's one IK search per batch of grasps
        calls["batches"] += 1
        return ik_goals(*a, **k)

    ctx.coarse_guide, ctx.ik_goals = coarse_guide, counted
    obj = s.object_spec("drawer0")
    la = LookaheadPlanner(ctx, obj, ctx.start())
    la.goal = next(st.value for st in obj.states if st.name == "opened")  # what the place asks for
    return la, calls


def test_a_batch_whose_coarse_guides_all_fail_is_followed_by_another():
    with MotionSession(drawer()) as s:
        la, calls = _planner(s, stuck=0)
        la.forward_coarse_guide()
        assert la.result.goals and calls["batches"] == 1  # the first grasp gets through
    with MotionSession(drawer()) as s:
        la, calls = _planner(s, stuck=3)  # a whole batch (up to lookahead_goals = 3 grasps) stuck
        la.forward_coarse_guide()
        assert la.result.goals and calls["batches"] >= 2 and calls["guides"] > 3
        assert len(la.result.paths[0][0]) >= 2 and la.result.paths[0][0][-1][-1] == la.goal


def test_the_batches_end_after_coarse_batches():
    with MotionSession(drawer()) as s:
        la, calls = _planner(s, stuck=10 ** 6)
        la.forward_coarse_guide()
        assert not la.result.goals and calls["batches"] == COARSE_BATCHES
