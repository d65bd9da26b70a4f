"""Property-based fuzzing of PDDL domains and problems: every example keeps the invariants of :mod:`fuzzlib`
and gives the status its label says (see :mod:`strategies` and :mod:`pddl_edits` for how the inputs are
drawn); most of them reach a planner."""

from __future__ import annotations

from strategies import assert_mostly_reaches_a_planner, pddl_case, tally


def test_pddl_keep_the_invariants_and_reach_a_planner(sandbox, fuzz_report):
    counts = tally(sandbox, pddl_case(), max_examples=40)
    fuzz_report(counts)
    assert_mostly_reaches_a_planner(counts)
