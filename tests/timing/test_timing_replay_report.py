"""What the replay's collision report says, checked against the geometry of a planar robot.

The tool (a 10 cm cube on two prismatic joints) moves past a pillar that spans x in [0.9, 1.1] and
y in [-0.1, 0.1]: along y = 0 at 1 m/s the colliding states are the sub-steps around x = 1, so the
first colliding state is the first 1 cm step with the tool's face past x = 0.85 (touching is allowed). The
segments here are mostly ``LoadedSegment`` s with two samples (as read back from ``trajectory.json``),
so every state between them is one the replay inserted.
"""

from __future__ import annotations

import numpy as np
import pytest
from replay_models import LIM, NAMES, PARCEL, TWIN, URDF

from vkc_up.errors import TimingError
from vkc_up.timing import parameterize
from vkc_up.timing.export import LoadedSegment
from vkc_up.timing.replay import Attachment, ReplayOptions, replay

pytest.importorskip("pybullet")


def _world(tmp_path):
    from vkc_up.motion.world import World

    (tmp_path / "planar.urdf").write_text(URDF)
    w = World()
    w.add_urdf("robot", str(tmp_path / "planar.urdf"), position=(0, 0, 0.5))
    w.add_box("pillar", (0.1, 0.1, 0.5), (1.0, 0.0, 0.5))
    return w


@pytest.fixture
def world(tmp_path):
    from vkc_up.motion.world import World

    decoy = World()  # connected first, so the replay's world is not the client a call without
    w = _world(tmp_path)  # physicsClientId reaches
    yield w
    w.close()
    decoy.close()


def _seg(t, q, action="(goto)", attached=()) -> LoadedSegment:
    t, q = np.asarray(t, float), np.asarray(q, float)
    zero = np.zeros_like(q)
    return LoadedSegment(0, action, tuple(attached), "toppra", 100.0, tuple(NAMES), t, q, zero, zero, None, None)


def _times(rep) -> list[float]:
    return [c.t for c in rep.collisions]


def test_states_between_two_samples_are_inserted_at_the_resolution(world):
    rep = replay(world, "robot", _seg([0.0, 2.0], [[0.0, 0.0], [2.0, 0.0]]))
    assert rep.ok is False and rep.states_checked == 201  # the start, then 200 steps of 1 cm
    times = _times(rep)
    assert rep.colliding_states == len(times) and 10 <= len(times) < 50
    steps = np.round(np.asarray(times) / 0.01, 6)
    np.testing.assert_array_equal(steps, np.arange(steps[0], steps[0] + len(steps)))  # contiguous 1 cm steps
    assert 0.85 <= times[0] <= 0.86 + 1e-9  # x = t along the segment
    assert {c.segment for c in rep.collisions} == {0} and rep.collisions[0].action == "(goto)"
    assert all("pillar" in c.contacts[0] for c in rep.collisions)
    fine = replay(world, "robot", _seg([0.0, 2.0], [[0.0, 0.0], [2.0, 0.0]]), options=ReplayOptions(resolution=0.004))
    assert fine.states_checked == 501 and 0.85 <= fine.collisions[0].t <= 0.856 + 1e-9


def test_segment_times_and_indices_follow_the_earlier_segments(world):
    away = _seg([0.0, 1.0], [[0.0, -1.0], [0.0, 0.0]], "(away)")  # moves along x = 0, far from the pillar
    wait = _seg([1.0, 1.5], [[0.0, 0.0], [0.0, 0.0]], "(wait)")
    through = _seg([1.5, 3.5], [[0.0, 0.0], [2.0, 0.0]], "(through)")  # global times, as read from a file
    rep = replay(world, "robot", [away, wait, through])
    assert rep.states_checked == 1 + 100 + 1 + 1 + 1 + 200
    assert {(c.segment, c.action) for c in rep.collisions} == {(2, "(through)")}
    times = _times(rep)
    assert 2.35 <= times[0] <= 2.36 + 1e-9  # x = t - 1.5 in the third segment


def test_trajectories_in_a_list_are_replayed_one_after_another(world):
    away = parameterize([[0.0, -1.0], [0.0, 0.0]], NAMES, LIM)
    through = parameterize([[0.0, 0.0], [2.0, 0.0]], NAMES, LIM)
    alone = replay(world, "robot", through)
    both = replay(world, "robot", [away, through])
    assert both.colliding_states == alone.colliding_states > 0
    assert [c.segment for c in both.collisions] == [1] * len(alone.collisions)
    assert both.collisions[0].action == "segment 1"
    np.testing.assert_allclose(_times(both), np.asarray(_times(alone)) + away.duration, atol=1e-9)


def test_checked_states_lie_on_the_trajectory_between_its_samples(world, monkeypatch):
    """Between control samples, the inserted states come from the trajectory's continuous form."""
    traj = parameterize([[0.0, 0.0], [0.0, 0.6], [2.0, 0.6]], NAMES, LIM, rate_hz=4.0)
    seen = []
    set_q_array = world.set_q_array
    monkeypatch.setattr(world, "set_q_array", lambda b, n, q: (seen.append(np.array(q, float)), set_q_array(b, n, q)))
    rep = replay(world, "robot", traj)
    body = world.body("robot")
    expected, times = [traj.q[0]], []
    for i in range(1, len(traj.t)):
        n = world.motion_steps(body, NAMES, traj.q[i - 1], traj.q[i])
        assert n > 1  # 4 Hz: sub-steps everywhere the tool moves
        times.extend(traj.t[i - 1] + (traj.t[i] - traj.t[i - 1]) * np.arange(1, n + 1) / n)
    expected.extend(traj.evaluate(np.asarray(times))[0])
    assert rep.ok and rep.states_checked == len(expected) == len(seen) - 1
    np.testing.assert_allclose(seen[0], traj.q[0])  # the start is set before anything is carried
    np.testing.assert_allclose(np.asarray(seen[1:]), np.asarray(expected), atol=1e-12)
    chords = np.asarray(seen[1:])
    linear = np.interp(np.asarray(times), traj.t, traj.q[:, 0])
    assert np.max(np.abs(chords[1:, 0] - linear)) > 1e-4  # not the straight line between samples


def test_margin_and_reporting_options(world):
    beside = _seg([0.0, 2.0], [[0.0, 0.16], [2.0, 0.16]])  # the tool's face passes 1 cm from the pillar's
    assert replay(world, "robot", beside).ok
    near = replay(world, "robot", beside, options=ReplayOptions(margin=0.015))
    assert not near.ok and near.colliding_states > 2
    few = replay(world, "robot", beside, options=ReplayOptions(margin=0.015, max_reported=2))
    assert few.colliding_states == near.colliding_states and _times(few) == _times(near)[:2]
    first = replay(world, "robot", beside, options=ReplayOptions(margin=0.015, stop_at_first=True))
    assert first.colliding_states == 1 and _times(first) == _times(near)[:1]


def test_summary_names_the_first_collision(world):
    rep = replay(world, "robot", _seg([0.0, 2.0], [[0.0, 0.0], [2.0, 0.0]], "(goto x)"))
    c = rep.collisions[0]
    assert rep.summary() == (f"replay: {rep.colliding_states} colliding state(s) of 201; first at t={c.t:.3f}s "
                             f"in segment 0 (goto x): {', '.join(c.contacts[:3])}")
    clear = replay(world, "robot", _seg([0.0, 1.0], [[0.0, -1.0], [0.0, 0.0]]))
    assert clear.summary() == "replay: 101 states, no collision"


def _with_parcel(world, tmp_path, y):
    (tmp_path / "parcel.urdf").write_text(PARCEL)
    world.add_urdf("parcel", str(tmp_path / "parcel.urdf"), position=(0.0, y, 0.5), fixed=False)
    return world.link_pose("parcel", -1)


def test_attachments_per_segment(world, tmp_path):
    parcel_at = _with_parcel(world, tmp_path, 0.6)
    down = _seg([0.0, 1.0], [[0.0, 0.0], [0.0, -0.6]])  # a parcel carried here ends at y = 0
    beside = _seg([1.0, 3.0], [[0.0, -0.6], [2.0, -0.6]])  # the tool passes 0.6 m beside the pillar
    carried = [Attachment("parcel", "tool")]
    assert replay(world, "robot", [down, beside], attachments={0: carried}).ok
    assert replay(world, "robot", [down, beside], attachments={1: carried}).ok  # the parcel 1.2 m beside
    for atts in ({0: carried, 1: carried}, carried):  # carried down to y = 0, then into the pillar
        rep = replay(world, "robot", [down, beside], attachments=atts)
        assert not rep.ok and {c.segment for c in rep.collisions} == {1}
        assert all("parcel" in c.contacts[0] for c in rep.collisions)
    for before, after in zip(parcel_at, world.link_pose("parcel", -1)):  # put back where it was
        np.testing.assert_allclose(after, before, atol=1e-9)


def test_every_carried_body_is_put_back(world, tmp_path):
    first = _with_parcel(world, tmp_path, 0.6)
    world.add_urdf("crate", str(tmp_path / "parcel.urdf"), position=(0.0, -0.6, 0.5), fixed=False)
    second = world.link_pose("crate", -1)
    up = _seg([0.0, 1.0], [[0.0, 0.0], [0.0, 0.3]])
    replay(world, "robot", up, attachments=[Attachment("parcel", "tool"), Attachment("crate", "tool")])
    for name, at in (("parcel", first), ("crate", second)):
        for before, after in zip(at, world.link_pose(name, -1)):
            np.testing.assert_allclose(after, before, atol=1e-9)


def test_an_attachment_keeps_its_offset_from_the_segment_start(world, tmp_path):
    _with_parcel(world, tmp_path, 0.3)
    diagonal = _seg([0.0, 2.0], [[0.0, 0.0], [2.0, -0.6]])  # the tool passes 0.3 m beside the pillar
    assert replay(world, "robot", diagonal).ok
    rep = replay(world, "robot", diagonal, attachments=[Attachment("parcel", "tool")])
    assert not rep.ok and all("parcel" in c.contacts[0] for c in rep.collisions)  # 0.3 m beside the tool


def test_bad_input_messages(world):
    traj = _seg([0.0, 1.0], [[0.3, 0.1], [0.5, 0.0]])
    with pytest.raises(TimingError) as info:
        replay(world, "robot", traj, joint_map={"jx": "nope"})
    assert str(info.value) == "replay: segment 0 ((goto)): body 'robot' has no movable joint(s) ['nope']"


def _revolute_twin(tmp_path):
    """TWIN with a revolute joint at the tip: the tip turns about z."""
    text = TWIN.replace('<link name="tip">', '<link name="hub"/><link name="tip">').replace(
        "</robot>", '<joint name="r" type="revolute"><parent link="hub"/><child link="tip"/>'
        '<axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint></robot>').replace(
        '<parent link="mid"/><child link="tip"/>', '<parent link="mid"/><child link="hub"/>')
    (tmp_path / "twin.urdf").write_text(text)
    return tmp_path / "twin.urdf"


def test_grasp_error_hook_scales_position_and_angle_errors(tmp_path):
    from vkc_up.motion.world import World
    from vkc_up.timing.replay import grasp_error_hook

    path = _revolute_twin(tmp_path)
    with World() as w:
        w.add_urdf("twin", str(path))
        hook = grasp_error_hook(w, "twin", "tip")  # 5 mm and 0.05 rad count as 1
        assert hook({"a": 0.0, "b": 0.0, "r": 0.0}) == pytest.approx(0.0, abs=1e-6)
        assert hook({"a": 0.01, "b": 0.0, "r": 0.0}) == pytest.approx(2.0, rel=1e-6)
        assert hook({"a": 0.0, "b": 0.0, "r": 0.1}) == pytest.approx(2.0, rel=1e-6)
        assert hook({"a": 0.002, "b": 0.0, "r": 0.025}) == pytest.approx(0.5, rel=1e-6)  # the larger of the two
        moved = grasp_error_hook(w, "twin", "tip", tip_pose=((0.03, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
                                 joint_map={"x": "a"})
        assert moved({"x": 0.03, "b": 0.0, "r": 0.0}) == pytest.approx(0.0, abs=1e-6)
        assert moved({"x": 0.0, "b": 0.0, "r": 0.0}) == pytest.approx(6.0, rel=1e-6)
        assert w.get_q("twin") == {"a": 0.0, "b": 0.0, "r": 0.0}
        with pytest.raises(TimingError) as info:
            grasp_error_hook(w, "twin", "nope", tip_pose=((0, 0, 0), (0, 0, 0, 1)))
        assert str(info.value) == "grasp_error_hook: body 'twin' has no link 'nope'"


def test_the_last_colliding_state_is_the_last_overlap(world):
    swept = replay(world, "robot", _seg([0.0, 2.0], [[0.0, 0.0], [2.0, 0.0]]))
    assert replay(world, "robot", _seg([0.0, 1.0], [[1.19, 0.0], [1.19, 0.0]])).ok  # 4 cm clear, checked alone
    assert swept.collisions[-1].t <= 1.15 + 1e-9  # the tool's back face leaves the pillar at x = 1.15
