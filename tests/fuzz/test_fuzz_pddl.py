"""Property-based fuzzing of PDDL domains and problems: every example keeps the invariants of :mod:`fuzzlib`
and gives the status its label says (see :mod:`strategies` and :mod:`pddl_edits` for how the inputs are
drawn); most of them reach a planner."""

from __future__ import annotations

from strategies import pddl_case, tally

#: the least share of examples that must reach a planner (a result with a status, not a refusal)
MIN_PLANNER_SHARE = 0.5


def test_pddl_keep_the_invariants_and_reach_a_planner(sandbox, fuzz_report):
    counts = tally(sandbox, pddl_case(), max_examples=40)
    fuzz_report(counts)
    assert counts.share("planner") >= MIN_PLANNER_SHARE, counts
    assert counts.labels["good"] and counts.labels["bad"], counts
