"""Tests of vkc_up.motion.session: chain changes keep one world state."""

from __future__ import annotations

import pybullet as pb
import pytest

from vkc_up.motion import scene_bodies
from vkc_up.motion.session import MotionSession
from vkc_up.scene.generators import arena


def _world_state(s: MotionSession) -> dict:
    """Everything a planner reads from the world, exactly: link frames and boxes of every body,
    joint values, the allowed-collision list and the contacts at the current state."""
    w = s.world
    out = {"acm": (dict(w.acm.disabled), dict(w.acm.tolerance)), "bodies": {}}
    for name, b in sorted(w.bodies.items()):
        links = sorted(i for i in b.link_refs if i >= 0)
        frames = [st[4:6] for st in pb.getLinkStates(b.uid, links, computeForwardKinematics=True,
                                                      physicsClientId=w.cid)] if links else []
        boxes = [pb.getAABB(b.uid, i, physicsClientId=w.cid) for i in sorted(b.link_refs)]
        out["bodies"][name] = (w.get_q(b), frames, boxes, dict(b.lever), dict(b.link_refs))
    out["contacts"] = sorted((str(c.a), str(c.b), c.distance) for c in w.contacts(margin=0.01))
    return out


def _attach_cycle(s: MotionSession) -> list[dict]:
    """Pick the stick, the cube through it, put the cube down, then the stick, at shifted arm values."""
    states = []
    for step, (action, name) in enumerate([("attach", "stick0"), ("attach", "marker0"),
                                           ("detach", "marker0"), ("detach", "stick0")]):
        getattr(s, action)(name)
        q = dict(s.vkc.q)
        q[s.arm_joints[0]] += 0.1 * (step + 1)
        s.set_q(q)
        states.append(_world_state(s))
    return states


@pytest.mark.slow  # two arena scenes
def test_detach_takes_the_parked_chain_back_as_a_fresh_load_would(monkeypatch):
    task = arena()
    with MotionSession(task) as s:
        start_uid = s.body.uid
        reused = _attach_cycle(s)
        assert s.body.uid == start_uid  # the robot alone again: the body of the start, not a new load
        assert len(list(s.workdir.glob("vkc_*.urdf"))) == 3  # robot, + stick, + stick and cube
    monkeypatch.setattr(scene_bodies, "PARKED_CHAINS", 0)  # every chain loaded from its file
    with MotionSession(task) as s:
        fresh = _attach_cycle(s)
        assert len(list(s.workdir.glob("vkc_*.urdf"))) == 5
    for a, b in zip(reused, fresh):
        assert a["acm"] == b["acm"] and a["contacts"] == b["contacts"]
        assert a["bodies"].keys() == b["bodies"].keys()
        for name in a["bodies"]:
            qa, fa, ba, la, ra = a["bodies"][name]
            qb, fb, bb, lb, rb = b["bodies"][name]
            assert qa == qb and fa == fb and ba == bb and la == lb and ra == rb, name
