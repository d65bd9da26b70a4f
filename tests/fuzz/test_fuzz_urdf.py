"""Property-based fuzzing of URDF files: every example keeps the invariants of :mod:`fuzzlib`
(see :mod:`strategies` for how the inputs are drawn)."""

from __future__ import annotations

from hypothesis import given, settings

from strategies import urdf_case, run_case


@settings(max_examples=100)
@given(case=urdf_case())
def test_urdf_keep_the_invariants(sandbox, case):
    run_case(sandbox, case)
