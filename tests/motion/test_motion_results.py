"""The typed record fields of an action result: written under summary.json's keys, merged over
stages with a later stage's figures winning field by field."""

from __future__ import annotations

import json

from vkc_up.motion.results import (ActionResult, ActionTimes, Contact, IKReport, SearchFacts, SeedReport,
                                   StraightLines, merged_facts)


def test_record_writes_the_fields_under_the_summary_keys():
    ik = IKReport(5, {"did not converge": 5}, (Contact("a <-> b", 2, -0.01),), budget_exhausted=True)
    res = ActionResult("(pick-vkc cube top vkc)", "pick", False, "no IK",
                       times=ActionTimes(ik_s=1.5, path_s=0.25), search=SearchFacts(ik_goals=3),
                       ik=ik, seeding=SeedReport(4, {"outside the seed box": 2}, 0.812345, None))
    rec = res.record()
    assert rec == {"ik_time_s": 1.5, "rrt_time_s": 0.25, "ik_goals": 3,
                   "ik": {"seeds": 5, "rejected": {"did not converge": 5},
                          "contacts": [{"pair": "a <-> b", "candidates": 2, "depth_m": -0.01}],
                          "budget_exhausted": True},
                   "base_seeds": {"seeds": 4, "rejected": {"outside the seed box": 2}, "reach_m": 0.8123,
                                  "closest_free_m": None}}
    assert res.to_dict()["details"] == rec
    json.dumps(res.to_dict())  # all of it JSON


def test_stage_facts_merge_field_by_field_and_the_tried_stages_are_recorded():
    first = ActionResult("a", "pick", True, times=ActionTimes(ik_s=1.0, path_s=2.0),
                         ik=IKReport(3, {}), stage="pre-grasp")
    second = ActionResult("a", "pick", False, "blocked", times=ActionTimes(path_s=0.5),
                          lines=StraightLines(approach_waypoints=7), stage="approach")
    facts = merged_facts([first, second])
    assert facts["times"] == ActionTimes(ik_s=1.0, path_s=0.5)  # the later stage's path time wins
    assert facts["lines"].approach_waypoints == 7 and facts["ik"] == IKReport(3, {})
    failed = ActionResult("a", "pick", False, "approach: blocked", tried=(first, second), **facts)
    rec = failed.record()
    assert [s["reason"] for s in rec["stages"]] == ["", "blocked"]
    assert rec["ik_time_s"] == 1.0 and rec["rrt_time_s"] == 0.5 and rec["approach_waypoints"] == 7
