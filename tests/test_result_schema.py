import json

import pytest

from vkc_up import PlanResult, PlanStats


def test_result_round_trips_to_json():
    res = PlanResult(status="solved", planner="fd:lama-first", domain="vkc",
                     plan=["(pick-vkc ball_1 table_1 vkc)"], stats=PlanStats(plan_length=1))
    data = json.loads(res.to_json())
    assert data["status"] == "solved"
    assert data["plan"] == ["(pick-vkc ball_1 table_1 vkc)"]
    for key in ("plan_length", "nodes_generated", "nodes_expanded", "time_total_s", "time_build_s",
                "time_ground_s", "time_search_s", "time_validate_s"):
        assert key in data["stats"]


def test_unknown_status_is_rejected():
    with pytest.raises(ValueError, match="unknown plan status"):
        PlanResult(status="maybe", planner="x", domain="vkc")
