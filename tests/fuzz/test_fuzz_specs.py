"""Property-based fuzzing of task specs (YAML): every example keeps the invariants of :mod:`fuzzlib` and
gives the exit status its label says (see :mod:`strategies` for how the inputs are drawn)."""

from __future__ import annotations

from strategies import spec_case, tally


def test_specs_keep_the_invariants(sandbox, fuzz_report):
    counts = tally(sandbox, spec_case(), max_examples=120)
    fuzz_report(counts)
    assert counts.labels["good"] and counts.labels["bad"], counts
    assert counts.stages["output"] + counts.stages["planner"] >= counts.labels["good"], counts
