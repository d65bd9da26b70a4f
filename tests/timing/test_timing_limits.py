import math

import pytest

from limit_oracle import assert_within_limits

from vkc_up.errors import TimingError
from vkc_up.timing import BaseLimitSettings, JointLimits, LimitDefaults, build_limits

NAMES = ["base_x", "base_y", "base_yaw", "shoulder", "elbow", "door_joint"]
URDF = {
    "shoulder": {"lower": -3.14, "upper": 3.14, "velocity": 3.14},
    "elbow": {"limit": {"lower": -3.0, "upper": 3.0, "velocity": 6.28}},
    "door_joint": {"lower": -1.57, "upper": 0.0, "velocity": 5.0},
}


def test_sources_compose_with_later_overriding_earlier():
    lim = build_limits(
        NAMES,
        URDF,
        base_joints=NAMES[:3],
        base=BaseLimitSettings(linear_velocity=0.8),
        objects={"door_joint": {"velocity": 0.5, "acceleration": 0.4}},
        overrides={"elbow": {"velocity": 2.0}},
        defaults=LimitDefaults(acceleration=4.0, jerk=40.0),
    )
    assert list(lim) == NAMES
    assert lim["base_x"].velocity == 0.8 and lim["base_y"].upper == 10.0
    assert lim["base_yaw"].lower == -math.inf and lim["base_yaw"].velocity == 1.5
    assert lim["shoulder"].velocity == 3.14 and lim["shoulder"].acceleration == 4.0
    assert lim["elbow"].velocity == 2.0 and lim["elbow"].lower == -3.0  # override keeps other fields
    assert lim["door_joint"].velocity == 0.5 and lim["door_joint"].acceleration == 0.4
    assert lim["door_joint"].jerk == 40.0 and lim["door_joint"].upper == 0.0


def test_missing_acceleration_names_the_joint():
    with pytest.raises(TimingError, match="joint 'shoulder': no acceleration, jerk limit"):
        build_limits(["shoulder"], URDF)


def test_urdf_velocity_zero_counts_as_missing():
    with pytest.raises(TimingError, match="joint 'wrist': no velocity"):
        build_limits(["wrist"], {"wrist": {"velocity": 0.0}}, defaults=LimitDefaults(1.0, 1.0))


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "fast"])
def test_bad_limit_value_names_the_joint(bad):
    with pytest.raises(TimingError, match="joint 'elbow'"):
        JointLimits("elbow", -1.0, 1.0, 1.0, bad, 1.0)
    with pytest.raises(TimingError, match="joint 'elbow'"):
        build_limits(["elbow"], {"elbow": {"velocity": bad}}, defaults=LimitDefaults(1.0, 1.0))


def test_position_interval_must_be_ordered_and_not_nan():
    with pytest.raises(TimingError, match="joint 'j'.*not below"):
        JointLimits("j", 1.0, 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(TimingError, match="joint 'j': lower position limit is NaN"):
        JointLimits("j", float("nan"), 1.0, 1.0, 1.0, 1.0)


def test_override_of_unknown_joint_is_an_error():
    with pytest.raises(TimingError, match="overrides name joint 'nope'"):
        build_limits(["shoulder"], URDF, overrides={"nope": {"velocity": 1.0}}, defaults=LimitDefaults(1.0, 1.0))


def test_base_joints_must_be_three_known_names():
    with pytest.raises(TimingError, match=r"\(x, y, yaw\)"):
        build_limits(NAMES, URDF, base_joints=NAMES[:2], defaults=LimitDefaults(1.0, 1.0))


def test_scaled_copy():
    lim = JointLimits("j", -1.0, 1.0, 2.0, 4.0, 8.0).scaled(0.5, 0.25, 0.5)
    assert (lim.velocity, lim.acceleration, lim.jerk, lim.lower) == (1.0, 1.0, 4.0, -1.0)


def test_limits_from_the_real_vkc_and_a_timed_path():
    import numpy as np

    from vkc_up.kinematics.models import husky_ur5e
    from vkc_up.kinematics.models.husky_ur5e import EE_LINK, HOME
    from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS, VirtualKinematicChain
    from vkc_up.timing import parameterize

    chain = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK)
    names = chain.joint_names
    lim = build_limits(names, chain.limits(), base_joints=VIRTUAL_BASE_JOINTS,
                       defaults=LimitDefaults(acceleration=3.0, jerk=30.0))
    assert lim["virtual_base_x"].velocity == BaseLimitSettings().linear_velocity
    arm = [n for n in names if n not in VIRTUAL_BASE_JOINTS]
    tree_joints = chain.tree.joints
    for n in arm:
        assert lim[n].velocity == tree_joints[n].velocity and lim[n].acceleration == 3.0
    start = np.array([0.0, 0.0, 0.0] + [HOME.get(n, 0.0) for n in arm])
    goal = start + np.r_[1.0, -0.5, 0.8, 0.3 * np.ones(len(arm))]
    path = np.linspace(start, goal, 7)
    path[3] += np.r_[0.2, 0.2, 0.0, 0.2 * np.ones(len(arm))]
    for method in ("toppra", "ruckig"):
        traj = parameterize(path, names, lim, method=method)
        assert traj.joint_names == tuple(names)
        assert_within_limits(traj, lim, path)
