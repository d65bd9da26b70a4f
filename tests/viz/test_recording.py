"""vkc_up.viz.recording: what the recorder samples from a real execution world, and the file."""

from __future__ import annotations

import numpy as np
import pytest

from tests.viz.conftest import DRIVE
from vkc_up.viz.recording import RecordingError, read_recording


def test_robot_nodes_move_with_the_base_and_the_rest_stays(drawer_recording):
    rec, _, x0, _ = drawer_recording
    robot = rec.owner_mask("robot")
    assert robot.any() and (~robot).any()  # the robot and the drawer / its table
    first, last = rec.poses[0], rec.poses[-1]
    assert np.isfinite(rec.poses).all()  # no body left the world
    # every robot shape moves by the base's displacement, nothing else moves
    np.testing.assert_allclose(last[robot, :3] - first[robot, :3], [[DRIVE, 0, 0]] * robot.sum(), atol=1e-6)
    np.testing.assert_allclose(last[~robot], first[~robot], atol=1e-9)
    # the joints recorded are the robot's, base x first, ending where the trajectory ends
    assert rec.joint_names[0] == "virtual_base_x"
    assert rec.q[0, 0] == pytest.approx(x0) and rec.q[-1, 0] == pytest.approx(x0 + DRIVE, abs=1e-6)
    assert np.all(np.abs(rec.qd) <= rec.velocity + 1e-6)


def test_timeline_and_actions(drawer_recording):
    rec, _, _, _ = drawer_recording
    assert rec.t[0] == 0 and np.all(np.diff(rec.t) > 0)
    assert list(np.unique(rec.action)) == [0, 1]
    (span,) = rec.actions
    assert (span.index, span.status) == (1, "failed") and span.t1 == pytest.approx(rec.duration)
    assert "colliding state" in span.reason and not rec.success
    assert rec.sample_at(-1.0) == 0 and rec.sample_at(1e9) == len(rec.t) - 1


def test_replay_contacts_and_the_failure_are_markers(drawer_recording):
    rec, _, _, report = drawer_recording
    assert report.collisions  # the drive hits a table
    contacts = [m for m in rec.markers if m.kind == "contact"]
    (failure,) = [m for m in rec.markers if m.kind == "failure"]
    assert [m.t for m in contacts] == pytest.approx([rec.actions[0].t0 + c.t for c in report.collisions])
    assert all("table1" in m.text for m in contacts)
    assert failure.t == pytest.approx(rec.duration) and failure.action == 1
    # a contact marker sits at the end effector of that moment, within the robot's sweep
    i = rec.sample_at(contacts[0].t)
    robot_x = rec.poses[:, rec.owner_mask("robot"), 0]
    assert robot_x[0].min() - 1.0 < contacts[0].position[0] < robot_x[-1].max() + 1.0
    assert rec.action[i] == 1


def test_shapes_carry_their_geometry(drawer_recording):
    rec, _, _, _ = drawer_recording
    shapes = {n.shape for n in rec.nodes}
    assert "box" in shapes
    for n in rec.nodes:
        assert len(n.rgba) == 4 and all(0 <= c <= 1 for c in n.rgba)
        assert (n.mesh >= 0) == (n.shape == "mesh")
    assert len({n.name for n in rec.nodes}) == len(rec.nodes)


def test_not_a_recording_is_one_clear_error(tmp_path, drawer_recording):
    bad = tmp_path / "x.npz"
    bad.write_text("hello")
    with pytest.raises(RecordingError, match="is not a vkc_up recording"):
        read_recording(bad)
    other = tmp_path / "other.npz"
    np.savez(other, a=np.zeros(2))
    with pytest.raises(RecordingError, match="is not a vkc_up recording"):
        read_recording(other)
