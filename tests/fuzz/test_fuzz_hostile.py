"""Issue 24's fuzz families, fixed-seed and small (the long profile: ``benchmarks/fuzz_hostile.py``)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

import hostile_cases as hc


@pytest.fixture(scope="module")
def box():
    from fuzzlib import Sandbox

    sandbox = Sandbox()
    yield sandbox
    sandbox.close()


@settings(max_examples=25)
@given(case=hc.special_case())
def test_special_files_are_refused_at_once(box, case):
    hc.run_file_case(box, case)


@settings(max_examples=15)
@given(case=hc.huge_case())
def test_huge_inputs_are_refused_within_a_memory_cap(box, case):
    hc.run_file_case(box, case)


@settings(max_examples=10)
@given(case=hc.concurrent_case())
def test_concurrent_runs_leave_one_whole_run(box, case):
    hc.run_concurrent_case(box, case)


@pytest.mark.slow
@settings(max_examples=4)
@given(case=hc.signal_case())
def test_a_signal_at_any_moment_leaves_no_process_no_temp_no_mix(box, case):
    hc.run_signal_case(box, case)
