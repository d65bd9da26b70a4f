"""Property-based fuzzing of URDF models: every example keeps the invariants of :mod:`fuzzlib` and gives
the exit status its label says (see :mod:`strategies` for how the inputs are drawn)."""

from __future__ import annotations

from strategies import tally, urdf_case


def test_urdf_keep_the_invariants(sandbox, fuzz_report):
    counts = tally(sandbox, urdf_case(), max_examples=100)
    fuzz_report(counts)
    assert counts.labels["good"] and counts.labels["bad"], counts
    assert counts.stages["output"] >= counts.labels["good"], counts
