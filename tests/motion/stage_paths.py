"""Checks the staged-motion tests share: where a link goes along a stage's path, that it goes straight,
which stage of a staged articulated place holds the object, and a replay of the stages after it."""

from __future__ import annotations

import numpy as np
import pytest


def link_positions(s, result, link, joints=None):
    """World positions of ``link`` along a result's path, setting the path's columns among ``joints``
    (default: the session's chain as it is now)."""
    joints = s.vkc.joint_names if joints is None else joints
    saved = s.vkc.q
    out = []
    for row in result.path:
        s.set_q({n: v for n, v in zip(result.joint_names, row) if n in joints})
        out.append(np.asarray(s.world.link_pose(s.body, link)[0]))
    s.set_q(saved)
    return np.array(out)


def assert_straight(points, direction, length):
    """The points run along ``direction`` for ``length`` (1 mm off the line at most)."""
    d = points[-1] - points[0]
    assert np.linalg.norm(d) == pytest.approx(length, abs=2e-3)
    assert float(d @ direction) / np.linalg.norm(d) > 0.999
    rel = points - points[0]
    off = rel - np.outer(rel @ direction, direction)
    assert np.max(np.linalg.norm(off, axis=1)) < 1e-3


def closed_chain_stage(place, obj):
    """The one stage of a staged articulated place whose chain holds ``obj``'s joint."""
    key = f"{obj.name}/{obj.joint}"
    held = [st for st in place.stages if key in st.object_path]
    assert len(held) == 1, [(st.stage, list(st.object_path)) for st in place.stages]
    return held[0]


def recheck_after_release(task, pick, place, base=None):
    """Replay the stages after the operate (release, retreat) in a freshly built scene, the object
    let go where the operate left it: each starts where the one before ended and is collision-free
    at 1 cm / 0.01 rad steps with the grasp allowance, and the last ends clear without it."""
    from vkc_up.motion.session import MotionSession
    from vkc_up.motion.world import dense_path_contacts

    obj = task.objects[0]
    operate = closed_chain_stage(place, obj)
    after = list(place.stages[place.stages.index(operate) + 1:])
    assert after and after[-1].stage == "retreat" and after[-1].ends_grasp
    with MotionSession(task, **({} if base is None else {"base": base})) as s:
        s.allow_grasp(obj.name)
        s.set_q(dict(zip(pick.joint_names, pick.path[-1])))
        s.attach(obj.name)
        s.set_q(dict(zip(operate.joint_names, operate.path[-1])))
        s.detach(obj.name)
        for st in after:
            assert np.allclose(st.path[0], [s.vkc.q[n] for n in st.joint_names], atol=1e-6), st.stage
            assert dense_path_contacts(s.world, s.body, st.joint_names, st.path) == [], st.stage
            s.set_q(dict(zip(st.joint_names, st.path[-1])))
        assert s.state().object_joints[obj.name][obj.joint] == pytest.approx(
            operate.object_path[f"{obj.name}/{obj.joint}"][-1], abs=1e-6)
        s.world.acm.remove_reason("grasp")
        s.world.refresh()
        assert s.world.contacts() == []
