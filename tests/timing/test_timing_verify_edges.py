"""``verify`` on hand-made trajectories whose values are known exactly: each limit holds up to and
including its tolerance and fails just past it, the report names the first failing sample, joint and
time, and records the largest ratio and its joint.

The trajectories here are not physical (the evaluator returns chosen values at every time), so each
check is exercised alone, at its boundary, with no backend in between.
"""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import TimingError
from vkc_up.timing import JointLimits, VerificationOptions, verify
from vkc_up.timing.trajectory import Trajectory
from vkc_up.timing.verify import check_times

NAMES = ("a", "b")
LIMITS = {n: JointLimits(n, -1.0, 1.0, 2.0, 4.0, 8.0) for n in NAMES}
OPTS = VerificationOptions()


def trajectory(q=(0.0, 0.0), qd=(0.0, 0.0), qdd=(0.0, 0.0), qddd=None, duration=1.0, when=None) -> Trajectory:
    """A trajectory whose evaluator returns the given rows at every time (``when(t)`` -> bool array:
    only there; zeros elsewhere), at rest unless ``qd`` says otherwise."""

    def rows(value, t):
        out = np.tile(np.asarray(value, float), (len(t), 1))
        if when is not None:
            out[~when(t)] = 0.0
        return out

    def evaluate(t):
        t = np.asarray(t, float)
        return rows(q, t), rows(qd, t), rows(qdd, t), None if qddd is None else rows(qddd, t)

    t = check_times(duration, 100.0)
    q0, qd0, qdd0, qddd0 = evaluate(t)
    return Trajectory(NAMES, t, q0, qd0, qdd0, qddd0, "toppra" if qddd is None else "ruckig", 100.0, evaluate)


def kinds(report) -> set[str]:
    words = ("below lower", "above upper", "velocity", "acceleration", "jerk", "not at rest", "leaves the checked path",
             "closed chain")
    return {w for w in words for v in report.violations if w in v}


def test_check_times_step_by_the_rate_and_end_on_the_duration():
    np.testing.assert_allclose(check_times(0.25, 10.0), [0.0, 0.1, 0.2, 0.25])
    np.testing.assert_allclose(check_times(0.2, 10.0), [0.0, 0.1, 0.2])
    np.testing.assert_allclose(check_times(0.3, 10.0), [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(check_times(0.0, 10.0), [0.0])
    assert len(check_times(1.0, 1000.0)) == 1001 and check_times(1.0, 1000.0)[-1] == 1.0
    # numpy's arange reaches 0.07 itself here (rounding): the end is not appended a second time
    t = check_times(0.07, 100.0)
    assert len(t) == 8 and t[-1] == 0.07 and np.all(np.diff(t) > 0)


def test_positions_hold_up_to_the_tolerance_and_fail_past_it():
    tol = OPTS.position_tol
    assert kinds(verify(trajectory(q=(-1.0 - tol, 1.0 + tol)), LIMITS)) == set()
    assert kinds(verify(trajectory(q=(-1.0 + tol / 2, 1.0 - tol / 2)), LIMITS)) == set()
    rep = verify(trajectory(q=(-1.0 - 2 * tol, 1.0 + 2 * tol)), LIMITS)
    assert rep.ok is False and kinds(rep) == {"below lower", "above upper"}
    assert rep.violations == [f"joint 'a' position {-1.0 - 2 * tol:.6g} below lower limit -1 at t=0.0000s",
                              f"joint 'b' position {1.0 + 2 * tol:.6g} above upper limit 1 at t=0.0000s"]


def test_rates_hold_up_to_their_tolerance_and_fail_past_it():
    edge = 2.0 * (1 + OPTS.rel_tol) + OPTS.abs_tol
    assert "velocity" not in kinds(verify(trajectory(qd=(edge, -edge)), LIMITS))
    loose = VerificationOptions(rel_tol=0.0, abs_tol=0.1)
    assert "velocity" not in kinds(verify(trajectory(qd=(2.05, 0.0)), LIMITS, options=loose))
    rep = verify(trajectory(qd=(2.2, 0.0)), LIMITS, options=loose)
    assert "velocity" in kinds(rep) and "acceleration" not in kinds(rep)


def test_the_report_names_the_first_failing_sample_and_the_largest_ratio():
    late = trajectory(qd=(0.5, 3.0), qdd=(1.0, 0.0), when=lambda t: t > 0.5)
    rep = verify(late, LIMITS)
    first = check_times(1.0, OPTS.check_rate_hz)
    t_first = first[first > 0.5][0]
    assert f"joint 'b' velocity 3 exceeds limit 2 at t={t_first:.4f}s" in rep.violations[0]
    assert rep.violations[0].endswith(f"({int((first > 0.5).sum())} sample-joint violations)")
    assert rep.max_ratio["velocity"] == pytest.approx(1.5) and rep.worst_joint["velocity"] == "b"
    assert rep.max_ratio["acceleration"] == pytest.approx(0.25) and rep.worst_joint["acceleration"] == "a"
    assert "jerk" not in rep.max_ratio  # a TOPPRA-like trajectory has no jerk to check
    assert rep.samples == len(first) and rep.check_rate_hz == OPTS.check_rate_hz
    q_late = verify(trajectory(q=(0.0, 3.0), when=lambda t: t > 0.5), LIMITS)
    assert q_late.violations == [f"joint 'b' position 3 above upper limit 1 at t={t_first:.4f}s"]


def test_rest_is_checked_on_velocity_and_for_jerk_limited_trajectories_on_acceleration():
    tol = OPTS.rest_tol
    assert "not at rest" not in kinds(verify(trajectory(qd=(tol, 0.0)), LIMITS))
    rep = verify(trajectory(qd=(2 * tol, 0.0)), LIMITS)
    assert rep.violations == [f"trajectory not at rest at its start (|qd| or |qdd| = {2 * tol:.3g})",
                              f"trajectory not at rest at its end (|qd| or |qdd| = {2 * tol:.3g})"]
    assert "not at rest" not in kinds(verify(trajectory(qdd=(1.0, 0.0)), LIMITS))  # TOPPRA starts with a step
    jerky = verify(trajectory(qdd=(1.0, 0.0), qddd=(0.0, 0.0)), LIMITS)
    assert "not at rest" in kinds(jerky) and jerky.max_ratio["jerk"] == 0.0


def test_closed_chain_is_evaluated_on_positions_up_to_its_tolerance():
    tol = OPTS.closed_chain_tolerance
    on_q = verify(trajectory(q=(0.5, 0.0), qd=(0.0, 0.0)), LIMITS, closed_chain=lambda q: tol * q["a"] / 0.5)
    assert "closed chain" not in kinds(on_q) and on_q.max_closed_chain_error == pytest.approx(tol)
    assert verify(trajectory(qd=(1e-7, 1.0)), LIMITS, closed_chain=lambda q: q["a"]).max_closed_chain_error == 0.0
    late = verify(trajectory(q=(0.5, 0.0), when=lambda t: t > 0.5), LIMITS, closed_chain=lambda q: q["a"])
    t_first = check_times(1.0, OPTS.closed_chain_rate_hz)
    t_first = t_first[t_first > 0.5][0]
    assert late.violations == [f"closed chain opens by 0.5 > {tol:g} at t={t_first:.4f}s"]


def test_path_deviation_holds_up_to_the_tolerance_and_names_the_time():
    path = [[0.0, 0.0], [1.0, 0.0]]
    edge = verify(trajectory(q=(0.5, OPTS.path_tolerance)), LIMITS, path)
    assert "leaves the checked path" not in kinds(edge) and edge.max_path_deviation == pytest.approx(0.02)
    assert edge.path_tolerance == OPTS.path_tolerance
    off = verify(trajectory(q=(0.5, 0.05), when=lambda t: t > 0.5), LIMITS, path)
    t_first = check_times(1.0, OPTS.check_rate_hz)
    t_first = t_first[t_first > 0.5][0]
    assert off.violations == [f"trajectory leaves the checked path by 0.05 > 0.02 at t={t_first:.4f}s"]
    custom = verify(trajectory(q=(0.5, 0.05)), LIMITS, path, options=VerificationOptions(path_tolerance=0.1))
    assert custom.ok and custom.path_tolerance == 0.1
    assert verify(trajectory(q=(0.5, 0.0)), LIMITS, [["0", "0"], ["1", "0"]]).ok  # numbers as text
    still = verify(trajectory(q=(0.5, 0.0)), LIMITS, [[0.5, 0.0]])  # one waypoint: a path that stays put
    assert still.ok and still.max_path_deviation == 0.0


def test_bad_paths_are_named():
    with pytest.raises(TimingError, match=r"^verify: path is not a numeric \(N, dof\) array$"):
        verify(trajectory(), LIMITS, [["x", "y"], ["z", "w"]])
    with pytest.raises(TimingError, match=r"^verify: path must be a finite \(N, dof\) array, got shape \(2, 2\)$"):
        verify(trajectory(), LIMITS, [[0.0, float("nan")], [1.0, 0.0]])
    with pytest.raises(TimingError, match=r"^path has 3 columns, trajectory has 2 joints$"):
        verify(trajectory(), LIMITS, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])


def test_raise_if_failed_lists_every_violation_and_to_dict_has_every_field():
    rep = verify(trajectory(q=(-2.0, 2.0)), LIMITS)
    with pytest.raises(TimingError) as err:
        rep.raise_if_failed()
    assert str(err.value) == "trajectory failed verification: " + "; ".join(rep.violations)
    with pytest.raises(TimingError, match="^segment 3 failed verification: "):
        rep.raise_if_failed("segment 3")
    verify(trajectory(), LIMITS).raise_if_failed()
    d = rep.to_dict()
    assert d == {"ok": False, "samples": rep.samples, "check_rate_hz": rep.check_rate_hz,
                 "max_ratio": rep.max_ratio, "worst_joint": rep.worst_joint, "max_path_deviation": None,
                 "path_tolerance": None, "max_closed_chain_error": None, "violations": rep.violations}
    assert d["max_ratio"] is not rep.max_ratio and d["violations"] is not rep.violations
