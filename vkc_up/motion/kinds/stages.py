"""Multi-stage kinds: an action planned as stages in order (approach, grasp, lift; place,
release, retreat), each on the scene the previous one left, as one result.

A :class:`Stage` plans one stage from the present state on the action's context and budget (the
``t0`` the kind started), or returns None when it has nothing to do (it is left out): on success it sets the end state itself (a grasp attaches, a release
detaches) and gives its result a ``state_after``; on failure it leaves the scene as it found it.
:func:`run_stages` runs them in order. When one fails, the stages before it are rolled back in
reverse (objects a stage attached are detached, objects it released are attached again where they
are, then the configuration and allowed collisions it started from are restored), and the
action fails with the stage's cause and a reason that names the stage. When all succeed, the
action's result holds them in ``stages`` (the execution times and replays each with the chain it
was planned on), its path is their rows in order when they share the joint names (else the last
stage's), its costs their sums, its ``state_after`` the last stage's.

Either way the action's record fields (times, counts, IK and seeding reports: what summary.json
shows) are the stages' merged in order, a later stage's value over an earlier one's
(:func:`~vkc_up.motion.results.merged_facts`: on failure the failing stage's IK and seeding
figures, on success the reaching stage's next to the others'); a failed action keeps the stages
it tried in ``tried``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from vkc_up.motion.results import ActionResult, FailureCause, merged_facts

if TYPE_CHECKING:  # pragma: no cover
    from vkc_up.motion.budget import Start
    from vkc_up.motion.kinds.context import ActionContext


@dataclass(frozen=True)
class Stage:
    """One stage: its name (``approach``, ``grasp``, ``lift`` ...) and ``plan(ctx, t0) ->
    ActionResult | None`` (see the module docstring)."""

    name: str
    plan: Callable[["ActionContext", "Start"], ActionResult | None]


def _snapshot(session):
    return dict(session.vkc.q), session.world.acm.copy(), list(session.vkc.attached)


def _roll_back(session, snap) -> None:
    """The scene back to ``snap`` from the end state of the stage that started there."""
    q, acm, held = snap
    for name in [o for o in session.vkc.attached if o not in held][::-1]:
        session.detach(name)
    for name in [o for o in held if o not in session.vkc.attached]:
        session.attach(name)  # released by the stage: taken again where the hand let it go
    session.set_q({n: v for n, v in q.items() if n in session.vkc.joint_names})
    session.restore_acm(acm)


def run_stages(ctx: ActionContext, label: str, kind: str, stages: Sequence[Stage],
               t0: Start) -> ActionResult:
    """Plan ``stages`` in order as one action (see the module docstring)."""
    s = ctx.session
    done: list[ActionResult] = []
    snaps = []
    for st in stages:
        snaps.append(_snapshot(s))
        res = st.plan(ctx, t0)
        if res is None:  # nothing to do (fingers already where they should be)
            snaps.pop()
            continue
        res.stage = st.name
        if not res.success:
            for snap in snaps[-2::-1]:
                _roll_back(s, snap)
            reason = f"{st.name}: {res.reason}"
            out = ctx.fail(label, kind, reason, t0, cause=res.cause or FailureCause.PATH_NOT_FOUND,
                           tried=tuple(done + [res]), **merged_facts(done + [res]))
            out.reached = res.reached  # a closed-chain stage that stopped short: where (settling)
            return out
        done.append(res)
    return joined(label, kind, done, t0)


def joined(label: str, kind: str, parts: Sequence[ActionResult], t0: Start) -> ActionResult:
    """One successful result over the stage results ``parts`` (see the module docstring)."""
    last = parts[-1]
    same = all(list(p.joint_names) == list(last.joint_names) for p in parts)
    if same:
        path = np.vstack([parts[0].path] + [p.path[1:] for p in parts[1:]])
        robot = {k: np.concatenate([parts[0].robot_path[k]] + [p.robot_path[k][1:] for p in parts[1:]])
                 for k in last.robot_path}
        objects = {k: np.concatenate([parts[0].object_path[k]] + [p.object_path[k][1:] for p in parts[1:]])
                   for k in last.object_path if all(k in p.object_path for p in parts)}
    else:
        path, robot, objects = last.path, last.robot_path, last.object_path
    errs = [p.max_grasp_error for p in parts if p.max_grasp_error is not None]
    return ActionResult(label, kind, True, "", list(last.joint_names), path, robot, objects,
                        base_cost=sum(p.base_cost for p in parts),
                        arm_cost=sum(p.arm_cost for p in parts), time_s=t0.seconds(),
                        state_after=last.state_after,
                        max_grasp_error=(max(e[0] for e in errs), max(e[1] for e in errs))
                        if errs else None,
                        evaluations=t0.spent(), stages=tuple(parts),
                        **merged_facts(parts))

