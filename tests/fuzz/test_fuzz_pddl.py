"""Property-based fuzzing of PDDL domains and problems: every example keeps the invariants of :mod:`fuzzlib`
(see :mod:`strategies` for how the inputs are drawn)."""

from __future__ import annotations

from hypothesis import given, settings

from strategies import pddl_case, run_case


@settings(max_examples=40)
@given(case=pddl_case())
def test_pddl_keep_the_invariants(sandbox, case):
    run_case(sandbox, case)
