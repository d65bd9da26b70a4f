"""Tests of vkc_up.motion.rrt: OMPL RRT-Connect with the world's validity and continuous checks."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import MotionError
from vkc_up.motion.rrt import RRTOptions, plan_rrt_connect
from vkc_up.motion.world import World, dense_path_contacts


@pytest.fixture
def walled_kuka(kuka_urdf):
    w = World()
    b = w.add_urdf("robot", kuka_urdf, self_collision=True)
    w.add_box("wall", [0.3, 0.01, 0.3], [0.5, 0, 0.5])  # a 2 cm wall between start and goal
    w.derive_acm(robot="robot")
    yield w, b
    w.close()


def _q(names, values):
    return dict(zip(names, values))


def test_path_around_wall_is_dense_collision_free_and_repeatable(walled_kuka):
    w, b = walled_kuka
    names = list(b.joints)
    s = _q(names, [-0.8, 0.8, 0, -0.5, 0, 0, 0])
    g = _q(names, [0.8, 0.8, 0, -0.5, 0, 0, 0])
    r1 = plan_rrt_connect(w, b, names, s, g, rng=np.random.default_rng(5),
                          options=RRTOptions(max_evaluations=60_000))
    assert r1.success, r1.reason
    assert r1.path[0] == pytest.approx(list(s.values()))
    assert r1.path[-1] == pytest.approx(list(g.values()))
    assert np.max(np.abs(np.diff(r1.path, axis=0))) <= 0.05 + 1e-9
    assert dense_path_contacts(w, b, names, r1.path) == []
    r2 = plan_rrt_connect(w, b, names, s, g, rng=np.random.default_rng(5))
    assert np.array_equal(r1.path, r2.path)


def test_start_or_goal_in_collision_is_reported(walled_kuka):
    w, b = walled_kuka
    names = list(b.joints)
    free = _q(names, [-0.8, 0.8, 0, -0.5, 0, 0, 0])
    hit = _q(names, [0.0, 0.9, 0, 0, 0, 0, 0])
    w.set_q(b, hit)
    assert w.in_collision()
    r = plan_rrt_connect(w, b, names, hit, free, rng=np.random.default_rng(0))
    assert not r.success and r.reason.startswith("start in collision")
    r = plan_rrt_connect(w, b, names, free, hit, rng=np.random.default_rng(0))
    assert not r.success and r.reason.startswith("goal in collision")
    with pytest.raises(MotionError, match="lacks a value"):
        plan_rrt_connect(w, b, names, {}, free, rng=np.random.default_rng(0))


def test_counts_end_the_search_so_a_seed_decides_the_path(walled_kuka):
    """The evaluation budget and ``max_checks`` are counts, not seconds: a budget too small to get
    round the wall fails after that many evaluations (state and motion checks, as the world's
    meter counts them); a generous one finds the same path twice from the same seed."""
    w, b = walled_kuka
    names = list(b.joints)
    s = _q(names, [-0.8, 0.8, 0, -0.5, 0, 0, 0])
    g = _q(names, [0.8, 0.8, 0, -0.5, 0, 0, 0])
    tight = RRTOptions(max_evaluations=360_000, max_checks=3, attempts=2)
    r = plan_rrt_connect(w, b, names, s, g, rng=np.random.default_rng(5), options=tight)
    assert not r.success and "no path" in r.reason
    assert r.states_checked <= 2 * (3 + 2)  # each search: the cap, plus start and goal checks
    small = RRTOptions(max_evaluations=40, attempts=1)
    spent = []
    for _ in range(2):
        mark = w.meter.count
        r = plan_rrt_connect(w, b, names, s, g, rng=np.random.default_rng(5), options=small)
        assert not r.success and "no path within 40 evaluations" in r.reason
        spent.append(w.meter.since(mark))
    # the same evaluations each time: the search ends at its first termination check past the
    # budget (one extension's motion checks beyond it, after the endpoint and direct-motion checks)
    assert spent[0] == spent[1] < 2_000
    wide = RRTOptions(max_evaluations=360_000, max_checks=100_000)
    r1 = plan_rrt_connect(w, b, names, s, g, rng=np.random.default_rng(5), options=wide)
    r2 = plan_rrt_connect(w, b, names, s, g, rng=np.random.default_rng(5), options=wide)
    assert r1.success and np.array_equal(r1.path, r2.path)
