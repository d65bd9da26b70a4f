"""Hypothesis profiles of the fuzz suite and its shared sandbox.

``ci`` (the default) is fixed-seed and bounded so that the suite runs in the normal test run;
``long`` is for ``benchmarks/fuzz.py`` (it sets the example count per input kind itself). Select one
with ``VKC_FUZZ_PROFILE=long``.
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


@pytest.fixture(scope="session")
def sandbox():
    from fuzzlib import Sandbox

    box = Sandbox()
    yield box
    box.close()
