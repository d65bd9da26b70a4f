import csv
import json
import os

import numpy as np
import pytest
from timing_paths import NAMES10, smooth_path, uniform_limits

from vkc_up.errors import TimingError
from vkc_up.timing import TimedSegment, parameterize, read_trajectory, write_trajectory


@pytest.fixture(scope="module")
def segments():
    rng = np.random.default_rng(31)
    a_names = NAMES10[:3]
    b_names = NAMES10[:3] + ["door_joint"]
    qa = smooth_path(rng, n=20, dof=3)
    qb = np.column_stack([smooth_path(rng, n=20, dof=3), np.linspace(0.0, 1.0, 20)])
    qb[:, :3] += qa[-1] - qb[0, :3]
    ta = parameterize(qa, a_names, uniform_limits(a_names), method="toppra")
    tb = parameterize(qb, b_names, uniform_limits(b_names), method="ruckig")
    return [
        TimedSegment("(goto-vkc base_0 door_1)", ta, attached=()),
        TimedSegment("(open-vkc door_1)", tb, attached=("door_1",)),
    ]


def test_json_round_trip(tmp_path, segments):
    jpath, cpath = write_trajectory(tmp_path / "out", segments, metadata={"task": "door"})
    loaded, doc = read_trajectory(tmp_path / "out")
    assert doc["joint_names"] == NAMES10[:3] + ["door_joint"]
    assert doc["metadata"] == {"task": "door"}
    assert [s.action for s in loaded] == [s.action for s in segments]
    assert loaded[1].attached == ("door_1",)
    t_offset = segments[0].trajectory.duration
    for seg, back, off in zip(segments, loaded, (0.0, t_offset)):
        tr = seg.trajectory
        assert back.joint_names == tr.joint_names and back.method == tr.method
        np.testing.assert_array_equal(back.q, tr.q)
        np.testing.assert_array_equal(back.qd, tr.qd)
        np.testing.assert_array_equal(back.qdd, tr.qdd)
        np.testing.assert_allclose(back.t, tr.t + off, atol=1e-12)
        assert back.verification["ok"] is True
    assert loaded[0].qddd is None and loaded[1].qddd is not None
    assert doc["duration_s"] == pytest.approx(sum(s.trajectory.duration for s in segments))
    assert sorted(os.listdir(tmp_path / "out")) == ["trajectory.csv", "trajectory.json"]  # no temp files


def test_csv_round_trip(tmp_path, segments):
    _, cpath = write_trajectory(tmp_path, segments)
    with open(cpath, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    assert header[:4] == ["time", "segment", "action", "attached"]
    assert "q:door_joint" in header and "qdd:joint_0" in header
    assert len(body) == sum(len(s.trajectory.t) for s in segments)
    col = header.index("q:joint_1")
    first = [r for r in body if r[1] == "0"]
    np.testing.assert_array_equal([float(r[col]) for r in first], segments[0].trajectory.q[:, 1])
    door = header.index("q:door_joint")
    assert all(r[door] == "" for r in first)  # joint absent from the first segment
    second = [r for r in body if r[1] == "1"]
    assert second[0][3] == "door_1"
    jerk = header.index("qddd:joint_2")  # the Ruckig segment's jerks; empty for the TOPPRA one
    assert all(r[jerk] == "" for r in first)
    np.testing.assert_array_equal([float(r[jerk]) for r in second], segments[1].trajectory.qddd[:, 2])
    np.testing.assert_array_equal([float(r[door]) for r in second], segments[1].trajectory.q[:, 3])


def test_bad_export_input(tmp_path, segments):
    with pytest.raises(TimingError, match="at least one segment"):
        write_trajectory(tmp_path, [])
    with pytest.raises(TimingError, match="no action label"):
        write_trajectory(tmp_path, [TimedSegment("", segments[0].trajectory)])
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "trajectory.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(TimingError, match="not a vkc_up.trajectory/1 file"):
        read_trajectory(tmp_path / "bad")
    with pytest.raises(TimingError, match="no such trajectory file"):
        read_trajectory(tmp_path / "missing.json")


def test_unwritable_content_leaves_nothing_behind(tmp_path, segments):
    import copy

    bad = copy.copy(segments[0].trajectory)
    bad.q = bad.q.copy()
    bad.q[1, 0] = np.nan
    out = tmp_path / "out"
    with pytest.raises(TimingError, match="cannot be written as JSON"):
        write_trajectory(out, [TimedSegment("(goto-vkc a b)", bad)])
    assert list(out.iterdir()) == []
    write_trajectory(out, segments)  # a good write then replaces nothing half-way
    before = (out / "trajectory.json").read_text()
    with pytest.raises(TimingError):
        write_trajectory(out, [TimedSegment("(goto-vkc a b)", bad)])
    assert (out / "trajectory.json").read_text() == before
