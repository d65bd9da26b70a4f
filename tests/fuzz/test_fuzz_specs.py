"""Property-based fuzzing of task specs (YAML): every example keeps the invariants of :mod:`fuzzlib`
(see :mod:`strategies` for how the inputs are drawn)."""

from __future__ import annotations

from hypothesis import given, settings

from strategies import spec_case, run_case


@settings(max_examples=120)
@given(case=spec_case())
def test_specs_keep_the_invariants(sandbox, case):
    run_case(sandbox, case)
