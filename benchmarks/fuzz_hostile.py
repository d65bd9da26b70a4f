"""The long profile of issue 24's fuzz families: special files, huge inputs, signals, concurrent runs.

Draws fresh random examples (Hypothesis, not derandomised) from ``tests/fuzz/hostile_cases.py`` and
checks the same invariants as the tests (``tests/fuzz/test_fuzz_hostile.py``); a failing example is
recorded and the run goes on, so the result counts every failure found.

Run::

    python benchmarks/fuzz_hostile.py --families special,huge,concurrent --examples 2000
    python benchmarks/fuzz_hostile.py --families signals --examples 2000 --max-seconds 1800

Writes ``benchmarks/results/fuzz_hostile_<families>.json`` (``--out``): per family, examples tried,
seconds, examples per second, failures and up to 20 failing examples.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "fuzz"))
sys.path.insert(0, str(ROOT / "tests"))

from hypothesis import HealthCheck, given, seed, settings  # noqa: E402

import hostile_cases  # noqa: E402
from fuzzlib import Sandbox  # noqa: E402


class _Stop(Exception):
    """Raised inside the property to end a family's run when its time budget is spent."""


def _clip(message: str, head: int = 300, tail: int = 1700) -> str:
    """The start of a failure's message (what broke) and its end (a traceback's exception)."""
    return message if len(message) <= head + tail else f"{message[:head]} [...] {message[-tail:]}"


def fuzz_family(family: str, examples: int, max_seconds: float | None, rng_seed: int, box: Sandbox) -> dict:
    """Run up to ``examples`` examples of one family (or until ``max_seconds``); never stops on a failure."""
    strategy, run = hostile_cases.FAMILIES[family]
    tried, failures = 0, []
    start = time.perf_counter()

    @seed(rng_seed)
    @settings(max_examples=examples, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck))
    @given(case=strategy())
    def prop(case):
        nonlocal tried
        if max_seconds is not None and time.perf_counter() - start > max_seconds:
            raise _Stop
        if tried and tried % 100 == 0:
            print(f"{family}: {tried} examples, {len(failures)} failures, {time.perf_counter() - start:.0f} s",
                  file=sys.stderr, flush=True)
        tried += 1
        try:
            run(box, case)
        except AssertionError as err:
            failures.append({"case": repr(case)[:400], "error": _clip(str(err))})
        except Exception as err:  # the harness itself failed on this input: counted, the run goes on
            failures.append({"case": repr(case)[:400], "error": _clip(f"harness: {type(err).__name__}: {err}")})
        else:
            return
        # on stderr as found: a long run shows its failures (and stays useful if stopped) before its end
        print(f"{family} #{tried}: {failures[-1]['error']!r}", file=sys.stderr, flush=True)

    try:
        prop()
    except _Stop:
        pass
    elapsed = time.perf_counter() - start
    return {"family": family, "examples": tried, "seconds": round(elapsed, 1),
            "examples_per_s": round(tried / elapsed, 2) if elapsed > 0 else None,
            "failures": len(failures), "failing_examples": failures[:20]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--families", default=",".join(hostile_cases.FAMILIES),
                    help=f"comma-separated, of {', '.join(hostile_cases.FAMILIES)}")
    ap.add_argument("--examples", type=int, default=2000)
    ap.add_argument("--max-seconds", type=float, default=None, help="time budget per family")
    ap.add_argument("--seed", type=int, default=24)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    families = [f for f in args.families.split(",") if f]
    box = Sandbox()
    results = []
    try:
        for family in families:
            r = fuzz_family(family, args.examples, args.max_seconds, args.seed, box)
            results.append(r)
            print(f"{family}: {r['examples']} examples in {r['seconds']} s, {r['failures']} invariant failures",
                  flush=True)
    finally:
        box.close()
    out = Path(args.out) if args.out else ROOT / "benchmarks" / "results" / f"fuzz_hostile_{'_'.join(families)}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()
    out.write_text(json.dumps({"machine": platform.platform(), "cpus": os.cpu_count(),
                               "load_average": [round(x, 2) for x in load], "seed": args.seed,
                               "families": results}, indent=2) + "\n")
    return 0 if all(r["failures"] == 0 for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
