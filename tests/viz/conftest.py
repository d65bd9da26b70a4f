"""A small real recording for the recording and viewer tests: the drawer task's execution world
(:class:`~vkc_up.motion.session.MotionSession`) with its robot driven 1.5 m along +x by a TOPPRA
trajectory, sampled by :class:`~vkc_up.viz.recording.RunRecorder` (no motion planning: fast). The
drive runs the base into a table: the replay's contacts become the recording's markers, and the
action is recorded as failed in the replay, as the pipeline would."""

from __future__ import annotations

import numpy as np
import pytest

#: How far the base drives along +x, m.
DRIVE = 1.5


def drive(session, dx: float = DRIVE):
    """A timed trajectory of the robot joints moving the base ``dx`` along x, the arm still."""
    from vkc_up.timing import LimitDefaults, build_limits, parameterize

    names = list(session.robot_joints)
    q0 = np.array([session.vkc.q[n] for n in names])
    q1 = q0.copy()
    q1[0] += dx
    limits = build_limits(names, urdf=session.vkc.limits(), base_joints=session.base_joints,
                          defaults=LimitDefaults(acceleration=2.0, jerk=20.0))
    return parameterize(np.stack([q0, q1]), names, limits), limits


@pytest.fixture(scope="module")
def drawer_recording(tmp_path_factory):
    """(recording written and read back, its path, the base's start x, the replay report)."""
    from vkc_up.scene.generators import drawer
    from vkc_up.motion.session import MotionSession
    from vkc_up.timing import ReplayOptions, replay
    from vkc_up.viz.recording import RunRecorder, read_recording

    with MotionSession(drawer()) as s:
        traj, limits = drive(s)
        x0 = s.vkc.q["virtual_base_x"]
        report = replay(s.world, "vkc", traj, options=ReplayOptions(max_reported=3))
        rec = RunRecorder(s, limits, rate_hz=10.0)
        rec.still(0)
        rec.trajectory(traj, 1, "(drive)", report.collisions)
        out = rec.finish([(1, "(drive)", "failed", report.summary())], False, "action 1 (drive) failed")
    path = out.write(tmp_path_factory.mktemp("rec") / "recording.npz")
    return read_recording(path), path, x0, report
