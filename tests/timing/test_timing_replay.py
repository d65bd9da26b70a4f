import numpy as np
import pytest
from replay_models import LIM, NAMES, PARCEL, TWIN, URDF

from vkc_up.errors import TimingError
from vkc_up.timing import JointLimits, TimedSegment, parameterize, read_trajectory, write_trajectory
from vkc_up.timing.replay import Attachment, ReplayOptions, replay

pytest.importorskip("pybullet")


@pytest.fixture
def world(tmp_path):
    from vkc_up.motion.world import World

    path = tmp_path / "planar.urdf"
    path.write_text(URDF)
    w = World()
    w.add_urdf("robot", str(path), position=(0, 0, 0.5))
    w.add_box("pillar", (0.1, 0.1, 0.5), (1.0, 0.0, 0.5))
    yield w
    w.close()


def test_straight_through_an_obstacle_collides_around_it_does_not(world):
    through = parameterize([[0.0, 0.0], [2.0, 0.0]], NAMES, LIM)
    rep = replay(world, "robot", through)
    assert not rep.ok and rep.colliding_states > 0
    first = rep.collisions[0]
    assert "pillar" in first.contacts[0] and 0.0 < first.t < through.duration
    around = parameterize([[0.0, 0.0], [0.0, 0.6], [2.0, 0.6], [2.0, 0.0]], NAMES, LIM)
    rep2 = replay(world, "robot", around)
    assert rep2.ok and rep2.states_checked >= len(around.t)  # ≤ 1 cm per 10 ms at 1 m/s: no sub-steps
    fine = replay(world, "robot", around, options=ReplayOptions(resolution=0.002))
    assert fine.ok and fine.states_checked > 3 * len(around.t)
    assert world.get_q("robot") == {"jx": 0.0, "jy": 0.0}  # state restored


def test_attached_body_is_carried_and_checked(world, tmp_path):
    (tmp_path / "parcel.urdf").write_text(PARCEL)
    world.add_urdf("parcel", str(tmp_path / "parcel.urdf"), position=(0.0, 0.6, 0.5), fixed=False)
    parcel_at = world.link_pose("parcel", -1)
    # the tool passes 0.6 m beside the pillar; the parcel, 0.6 m beside the tool, runs into it
    traj = parameterize([[0.0, 0.0], [0.0, -0.6], [2.0, -0.6]], NAMES, LIM)
    assert replay(world, "robot", traj).ok
    rep = replay(world, "robot", [TimedSegment("(carry parcel)", traj, ("parcel",))],
                 attachments=[Attachment("parcel", "tool")])
    assert not rep.ok and any("parcel" in c for c in rep.collisions[0].contacts)
    assert rep.collisions[0].action == "(carry parcel)"
    for before, after in zip(parcel_at, world.link_pose("parcel", -1)):  # put back where it was
        np.testing.assert_allclose(after, before, atol=1e-9)


def test_replay_from_the_written_file(world, tmp_path):
    traj = parameterize([[0.0, 0.0], [2.0, 0.0]], NAMES, LIM, method="ruckig")
    write_trajectory(tmp_path / "plan", [TimedSegment("(goto x)", traj)])
    loaded, _ = read_trajectory(tmp_path / "plan")
    rep = replay(world, "robot", loaded, options=ReplayOptions(stop_at_first=True))
    assert not rep.ok and rep.colliding_states == 1 and rep.collisions[0].action == "(goto x)"


def test_bad_replay_input_raises_and_restores_the_world(world):
    traj = parameterize([[0.3, 0.1], [0.5, 0.0]], NAMES, LIM)
    with pytest.raises(TimingError, match="no movable joint"):
        replay(world, "robot", traj, joint_map={"jx": "nope"})
    with pytest.raises(TimingError, match="replay"):
        replay(world, "ghost", traj)
    with pytest.raises(TimingError, match="attachment"):
        replay(world, "robot", traj, attachments=[Attachment("ghost", "tool")])
    # the failed attachment came after the body was set to the trajectory's start
    assert world.get_q("robot") == {"jx": 0.0, "jy": 0.0}


def test_grasp_error_hook_checks_the_closed_chain(tmp_path):
    from vkc_up.errors import TimingError as TE
    from vkc_up.motion.world import World
    from vkc_up.timing import VerificationOptions
    from vkc_up.timing.replay import grasp_error_hook

    (tmp_path / "twin.urdf").write_text(TWIN)
    with World() as w:
        w.add_urdf("twin", str(tmp_path / "twin.urdf"))
        hook = grasp_error_hook(w, "twin", "tip", position_tolerance=1e-3)
        lim = {n: JointLimits(n, -2, 2, 1.0, 2.0, 20.0) for n in ("a", "b")}
        opts = VerificationOptions(closed_chain_tolerance=1.0)
        s = np.linspace(0.0, 0.5, 6)
        closed = np.column_stack([s, -s])  # the tip stays put: the chain stays closed
        traj = parameterize(closed, ["a", "b"], lim, closed_chain=hook, verify_options=opts)
        assert traj.report.max_closed_chain_error < 1e-6
        opened = np.column_stack([s, -0.5 * s])  # the tip drifts by up to 0.25 m
        with pytest.raises(TE, match="closed chain opens"):
            parameterize(opened, ["a", "b"], lim, closed_chain=hook, verify_options=opts)
        assert w.get_q("twin") == {"a": 0.0, "b": 0.0}
        with pytest.raises(TE, match="no link"):
            grasp_error_hook(w, "twin", "nope")
