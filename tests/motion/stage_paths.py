"""Checks the grasp-stage tests share: where a link goes along a stage's path, and that it goes straight."""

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
