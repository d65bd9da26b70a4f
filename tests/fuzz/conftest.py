"""Hypothesis profiles of the fuzz suite and its shared sandbox.

``ci`` (the default) is fixed-seed and bounded so that the suite runs in the normal test run;
``long`` is for ``benchmarks/fuzz.py`` (it sets the example count per input kind itself). Select one
with ``VKC_FUZZ_PROFILE=long``. Each fuzz test's tally (how many examples were refused, reached a
planner, wrote their output; good / bad / unknown labels; edits) is printed under "fuzz statistics"
at the end of the run.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                      HealthCheck.filter_too_much, HealthCheck.large_base_example])
settings.register_profile("ci", derandomize=True, database=None, **_COMMON)
settings.register_profile("long", derandomize=False, database=None, **_COMMON)
settings.load_profile(os.environ.get("VKC_FUZZ_PROFILE", "ci"))


#: lines for the terminal summary: one tally of stages, labels and edits per fuzz test
REPORT: list[str] = []


@pytest.fixture
def fuzz_report(request):
    """Record a line (a :class:`strategies.Tally`) for the "fuzz statistics" section of the summary."""
    return lambda tally: REPORT.append(f"{request.node.name}: {tally}")


def pytest_terminal_summary(terminalreporter):
    if REPORT:
        terminalreporter.section("fuzz statistics")
        for line in REPORT:
            terminalreporter.write_line(line)


@pytest.fixture(scope="session")
def sandbox():
    from fuzzlib import Sandbox

    box = Sandbox()
    yield box
    box.close()
