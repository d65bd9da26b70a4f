"""Property-based fuzzing of CLI argument vectors: every example keeps the invariants of :mod:`fuzzlib`
and gives the exit status its label says (see :mod:`strategies` for how the inputs are drawn); most of
them pass argument parsing and reach a planner."""

from __future__ import annotations

from strategies import cli_case, tally

#: the least share of examples that must reach a planner (a plan / solve result with a status)
MIN_PLANNER_SHARE = 0.5


def test_cli_keep_the_invariants_and_reach_a_planner(sandbox, fuzz_report):
    counts = tally(sandbox, cli_case(), max_examples=150)
    fuzz_report(counts)
    assert counts.share("planner") >= MIN_PLANNER_SHARE, counts
    assert counts.labels["good"] and counts.labels["bad"], counts
