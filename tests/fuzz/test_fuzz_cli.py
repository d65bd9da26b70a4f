"""Property-based fuzzing of CLI argument vectors: every example keeps the invariants of :mod:`fuzzlib`
(see :mod:`strategies` for how the inputs are drawn)."""

from __future__ import annotations

from hypothesis import given, settings

from strategies import cli_case, run_case


@settings(max_examples=150)
@given(case=cli_case())
def test_cli_keep_the_invariants(sandbox, case):
    run_case(sandbox, case)
