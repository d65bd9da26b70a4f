import numpy as np
import pytest
from timing_paths import polyline_path, smooth_path, uniform_limits

from vkc_up.errors import TimingError
from vkc_up.timing import GeometricPath, PathOptions, parameterize, validate_waypoints
from vkc_up.timing.path import densify

NAMES = ["a", "b", "c"]
LIM = uniform_limits(NAMES, bound=5.0)


def test_one_waypoint_is_rejected():
    with pytest.raises(TimingError, match="1 waypoint"):
        parameterize([[0.0, 0.0, 0.0]], NAMES, LIM)


def test_repeated_waypoints_are_rejected_with_their_indices():
    q = [[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0]]
    with pytest.raises(TimingError, match="waypoints 1 and 2 repeat"):
        parameterize(q, NAMES, LIM)


def test_repeated_waypoints_can_be_dropped():
    q = [[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0]]
    out = validate_waypoints(q, NAMES, LIM, PathOptions(on_repeated="drop"))
    assert out.shape == (3, 3)
    with pytest.raises(TimingError, match="zero length"):
        validate_waypoints([[1, 0, 0]] * 3, NAMES, LIM, PathOptions(on_repeated="drop"))


def test_nan_names_index_and_joint():
    q = np.zeros((4, 3))
    q[:, 0] = np.arange(4)
    q[2, 1] = np.nan
    with pytest.raises(TimingError, match="waypoint 2 joint 'b' is nan"):
        parameterize(q, NAMES, LIM)


def test_mismatched_joint_names():
    q = np.linspace(0, 1, 5)[:, None] * np.ones(3)
    with pytest.raises(TimingError, match="3 columns but 2 joint names"):
        parameterize(q, ["a", "b"], LIM)
    with pytest.raises(TimingError, match="joint 'z' has no limits"):
        parameterize(q, ["a", "b", "z"], LIM)
    with pytest.raises(TimingError, match="joint names repeat"):
        parameterize(q, ["a", "a", "b"], LIM)


def test_waypoint_outside_position_limits_names_it():
    q = np.linspace(0, 6, 5)[:, None] * np.array([1.0, 0.0, 0.0])
    with pytest.raises(TimingError, match="waypoint 4 joint 'a' = 6 is above upper limit 5"):
        parameterize(q, NAMES, LIM)


def test_bad_method_and_rate():
    q = np.linspace(0, 1, 5)[:, None] * np.ones(3)
    with pytest.raises(TimingError, match="unknown timing method"):
        parameterize(q, NAMES, LIM, method="magic")
    with pytest.raises(TimingError, match="rate_hz"):
        parameterize(q, NAMES, LIM, rate_hz=0.0)


def test_densify_keeps_waypoints_and_bounds_spacing():
    q = polyline_path(np.random.default_rng(3), n=5, dof=4)
    dense, idx = densify(q, 0.25, 0.02)
    np.testing.assert_array_equal(dense[idx], q)
    steps = np.linalg.norm(np.diff(dense, axis=0), axis=1)
    assert steps.max() <= 0.25 + 1e-12
    assert steps.min() >= 0.02 - 1e-12


def test_densify_leaves_short_segments_alone():
    q = smooth_path(np.random.default_rng(4), n=400, dof=3, amplitude=0.3)
    assert np.linalg.norm(np.diff(q, axis=0), axis=1).max() < 0.25
    dense, _ = densify(q, 0.25, 0.02)
    np.testing.assert_array_equal(dense, q)


def test_spline_interpolates_and_stays_near_polyline():
    q = polyline_path(np.random.default_rng(5), n=6, dof=10)
    gp = GeometricPath(q, [f"j{i}" for i in range(10)])
    for param in ("chord", "uniform"):
        spl = gp.spline(param)
        ss = spl.ss_waypoints
        np.testing.assert_allclose(spl(ss[gp.waypoint_index]), q[gp.kept], atol=1e-12)
        dense_eval = spl(np.linspace(ss[0], ss[-1], 5000))
        assert gp.distance_to_polyline(dense_eval, 0.001).max() < 0.01


def test_simplify_drops_jitter_but_keeps_corners():
    from vkc_up.timing.path import simplify

    rng = np.random.default_rng(6)
    corners = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    line = np.vstack([np.linspace(corners[0], corners[1], 40), np.linspace(corners[1], corners[2], 40)[1:]])
    noisy = line + rng.normal(scale=2e-4, size=line.shape)
    noisy[[0, -1]] = line[[0, -1]]
    kept = simplify(noisy, 1e-3)
    assert kept[0] == 0 and kept[-1] == len(noisy) - 1
    assert 39 in kept and len(kept) <= 6  # the corner survives, the jitter does not
    gp = GeometricPath(noisy, NAMES)
    spl = gp.spline()
    ss = spl.ss_waypoints
    assert gp.distance_to_polyline(spl(np.linspace(ss[0], ss[-1], 3000)), 0.0005).max() < 0.005
