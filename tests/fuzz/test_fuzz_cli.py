"""Property-based fuzzing of CLI argument vectors: every example keeps the invariants of :mod:`fuzzlib`
and gives the exit status its label says (see :mod:`strategies` for how the inputs are drawn); most of
them pass argument parsing and reach a planner."""

from __future__ import annotations

from strategies import assert_mostly_reaches_a_planner, cli_case, tally


def test_cli_keep_the_invariants_and_reach_a_planner(sandbox, fuzz_report):
    counts = tally(sandbox, cli_case(), max_examples=150)
    fuzz_report(counts)
    assert_mostly_reaches_a_planner(counts)
