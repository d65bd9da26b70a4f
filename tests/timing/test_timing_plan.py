import numpy as np
import pytest
from limit_oracle import assert_within_limits
from timing_paths import smooth_path, uniform_limits

from vkc_up.errors import TimingError
from vkc_up.motion.results import ActionResult, RobotState
from vkc_up.timing import read_trajectory, write_trajectory
from vkc_up.timing.plan import time_actions

ARM = ["j0", "j1", "j2"]
OBJ = "drawer0_joint"


def _results():
    rng = np.random.default_rng(41)
    pick = smooth_path(rng, n=15, dof=3)
    pick = np.vstack([pick[:1], pick])  # a repeated first waypoint, as stitched plans have
    off = smooth_path(rng, n=12, dof=3)
    pull = np.column_stack([pick[-1] + 0.2 * (off - off[0]), np.linspace(0.0, 0.5, 12)])
    hold = np.repeat(pull[-1:], 3, axis=0)  # an action that does not move
    st = lambda held: RobotState(base=(0, 0, 0), arm={}, held=list(held))  # noqa: E731
    return [
        ActionResult("(pick-vkc drawer0 closed vkc)", "pick", True, joint_names=ARM, path=pick,
                     state_after=st(["drawer0"])),
        ActionResult("(place-vkc drawer0 opened vkc)", "place-articulated", True, joint_names=ARM + [OBJ],
                     path=pull, state_after=st([])),
        ActionResult("(wait)", "goto", True, joint_names=ARM + [OBJ], path=hold, state_after=st([])),
    ]


@pytest.mark.parametrize("method", ["toppra", "ruckig"])
def test_plan_segments_carry_actions_and_attachments(tmp_path, method):
    segs = time_actions(_results(), uniform_limits(ARM + [OBJ]), method=method)
    assert [s.action for s in segs] == [r.action for r in _results()]
    assert [tuple(s.attached) for s in segs] == [(), ("drawer0",), ()]
    for seg, res in zip(segs, _results()):
        assert_within_limits(seg.trajectory, uniform_limits(ARM + [OBJ])
                             if len(res.joint_names) == 4 else uniform_limits(ARM), res.path)
    assert segs[2].trajectory.duration == 0.0 and segs[2].trajectory.info["stationary"]
    write_trajectory(tmp_path, segs)
    loaded, doc = read_trajectory(tmp_path)
    assert [s.attached for s in loaded] == [(), ("drawer0",), ()]
    assert doc["duration_s"] == pytest.approx(segs[0].trajectory.duration + segs[1].trajectory.duration)


def test_failed_action_and_bad_path_name_the_action():
    res = _results()
    res[1].success, res[1].path, res[1].reason = False, None, "no IK"
    with pytest.raises(TimingError, match=r"\(place-vkc drawer0 opened vkc\): .*no IK"):
        time_actions(res, uniform_limits(ARM + [OBJ]))
    res = _results()
    res[0].path[3, 1] = np.nan
    with pytest.raises(TimingError, match=r"\(pick-vkc drawer0 closed vkc\): path waypoint 3 joint 'j1'"):
        time_actions(res, uniform_limits(ARM + [OBJ]))


def test_limits_may_come_per_action():
    seen = []

    def per_action(res):
        seen.append(res.action)
        return uniform_limits(res.joint_names)

    time_actions(_results()[:2], per_action)
    assert seen == ["(pick-vkc drawer0 closed vkc)", "(place-vkc drawer0 opened vkc)"]
