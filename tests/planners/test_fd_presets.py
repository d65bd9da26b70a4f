"""Fast Downward presets, raw search strings, statuses, statistics and the dispatcher."""

import os

import pytest

from vkc_up.domains import build_problem
from vkc_up.scene.generators import rearrange
from vkc_up.errors import PlanningError
from vkc_up.planners import solve
from vkc_up.planners.fast_downward import PRESETS, parse_planner, parse_log

PROBLEM = build_problem(rearrange(4, seed=3), "vkc")


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_every_preset_solves_and_reports(preset):
    res = solve(PROBLEM, f"fd:{preset}", domain="vkc", time_build_s=0.25)
    assert res.status == "solved" and res.planner == f"fd:{preset}"
    s = res.stats
    assert s.plan_length == len(res.plan) and s.nodes_generated >= s.nodes_expanded > 0
    assert s.time_build_s == 0.25
    assert s.time_total_s == pytest.approx(s.time_build_s + s.time_ground_s + s.time_search_s)
    assert 0 < s.extra["fd_translate_s"] == s.time_ground_s
    assert 0 < s.extra["fd_search_s"] < s.time_search_s
    assert s.time_validate_s > 0
    assert res.up_plan is not None


def test_optimal_presets_agree_on_length():
    a = solve(PROBLEM, "fd:astar-blind")
    b = solve(PROBLEM, "fd:astar-lmcut")
    assert a.stats.plan_length == b.stats.plan_length
    assert b.stats.nodes_expanded <= a.stats.nodes_expanded  # lmcut is informed, blind is not


def test_raw_search_string_with_spaces():
    res = solve(PROBLEM, "fd:'lazy_greedy([ff()], preferred=[ff()])'")
    assert res.status == "solved"
    assert res.stats.extra["fd_config"] == "lazy_greedy([ff()], preferred=[ff()])"
    assert solve(PROBLEM, "fd:eager_greedy([add()])").status == "solved"


def test_parse_planner():
    assert parse_planner("fd").alias == "lama-first"
    assert parse_planner("fd:lazy-gbfs-ff").search == "lazy_greedy([ff()], preferred=[ff()])"
    assert parse_planner('fd:"astar(blind())"').search == "astar(blind())"
    with pytest.raises(PlanningError, match="unknown Fast Downward preset 'lama'"):
        parse_planner("fd:lama")
    with pytest.raises(PlanningError, match="empty Fast Downward search string"):
        parse_planner("fd:''")


def test_bad_search_string_is_a_planning_error():
    with pytest.raises(PlanningError, match="Fast Downward rejected the search string 'astar\\(nope\\(\\)\\)'"):
        solve(PROBLEM, "fd:'astar(nope())'")


def test_timeout_status():
    big = build_problem(rearrange(12, seed=0), "conventional")
    res = solve(big, "fd:astar-blind", timeout_s=0.3)
    assert res.status == "timeout" and res.plan == [] and "0.3" in res.message


@pytest.mark.parametrize("planner, needle", [
    ("magic", "unknown planner 'magic'"),
    ("", "non-empty string"),
    ("fdx:lama-first", "unknown planner"),
])
def test_dispatch_rejects_unknown_planners(planner, needle):
    with pytest.raises(PlanningError, match=needle):
        solve(PROBLEM, planner)


def test_dispatch_rejects_bad_timeouts():
    with pytest.raises(PlanningError, match="timeout must be"):
        solve(PROBLEM, "fd", timeout_s=0)


def test_no_translator_output_left_in_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert solve(PROBLEM, "fd").status == "solved"
    assert os.listdir(tmp_path) == []


def test_parse_log_takes_the_last_numbers():
    log = ("Done! [0.010s CPU, 0.012s wall-clock]\n"
           "[t=0.1s, 1 KB] Expanded 3 state(s).\n[t=0.1s, 1 KB] Generated 9 state(s).\n"
           "[t=0.2s, 1 KB] Expanded 5 state(s).\n[t=0.2s, 1 KB] Evaluated 7 state(s).\n"
           "[t=0.2s, 1 KB] Generated 11 state(s).\n[t=0.2s, 1 KB] Total time: 0.2s\n")
    assert parse_log(log) == {"translate_wall_s": 0.012, "search_total_s": 0.2, "generated": 11,
                              "expanded": 5, "evaluated": 7}
    assert parse_log("")["generated"] is None
