"""PyBullet world, IK, RRT-Connect (OMPL), trajectory optimisation, action instantiation.

Modules (PyBullet and OMPL are imported by the modules that need them):

* :mod:`~vkc_up.motion.world` — PyBullet DIRECT world, joint values by name, collision checks with a
  derived allowed-collision list (:mod:`~vkc_up.motion.acm`), continuous motion checks;
* :mod:`~vkc_up.motion.ik` — verified damped-least-squares IK with random restarts and free axes;
* :mod:`~vkc_up.motion.rrt` — OMPL RRT-Connect (multi-goal), simplification, interpolation;
* :mod:`~vkc_up.motion.articulated` — closed-chain continuation along an object joint;
* :mod:`~vkc_up.motion.session` — the VKC + world of one task spec, attach / detach;
* :mod:`~vkc_up.motion.actions` — the action runner: it parses each action and runs its kind
  (:mod:`~vkc_up.motion.registry`) on a fresh context with the path-planner strategy;
* :mod:`~vkc_up.motion.kinds` — one module per action kind (``goto-vkc``, ``pick-vkc``,
  ``place-vkc``, the conventional ``move`` / ``pick`` / ``place`` / ``open`` / ``close``, the
  tool-use push ...) and the steps they share (context, strategies, IK goals, reach, closed
  chain, hand-offs); :mod:`~vkc_up.motion.lookahead` chooses a pick's grasp for the motion after it;
* :mod:`~vkc_up.motion.plan_exec` — a whole plan with retries, joint-goal tolerance, backtracking,
  each as the action's kind allows;
* :mod:`~vkc_up.motion.options` — :class:`MotionOptions`, :class:`PlanExecutionOptions`;
* :mod:`~vkc_up.motion.results` — :class:`ActionResult`, costs, scene state.

Example::

    from vkc_up.scene.generators import get_task
    from vkc_up.motion import ActionRunner, MotionSession

    task = get_task("drawer")
    with MotionSession(task) as scene:
        runner = ActionRunner(scene, seed=0)
        for r in runner.execute_plan(["(pick-vkc drawer0 drawer0_closed vkc)",
                                      "(place-vkc drawer0 drawer0_opened vkc)"]):
            print(r.action, r.success, r.base_cost, r.arm_cost, r.time_s)
"""

from __future__ import annotations

__all__ = ["ActionResult", "ActionRunner", "MotionOptions", "MotionSession", "PlanExecutionOptions",
           "RobotState", "parse_action"]


def __getattr__(name: str):
    if name in ("ActionRunner", "MotionOptions", "PlanExecutionOptions", "parse_action"):
        from vkc_up.motion import actions

        return getattr(actions, name)
    if name == "MotionSession":
        from vkc_up.motion.session import MotionSession

        return MotionSession
    if name in ("ActionResult", "RobotState"):
        from vkc_up.motion import results

        return getattr(results, name)
    raise AttributeError(f"module 'vkc_up.motion' has no attribute {name!r}")
