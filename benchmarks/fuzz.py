"""The fuzz suite's long profile: many examples per input kind, with examples per second and failures.

The test run (``tests/fuzz/``) tries a fixed, small set of examples per input kind; this script draws
fresh random ones (Hypothesis, not derandomised) from the same strategies (``tests/fuzz/strategies.py``)
and checks the same invariants (``tests/fuzz/fuzzlib.py``): exit status 0 / 1 / 2 (2 for known-bad
input, and the status a labelled example must give), no traceback, stderr <= 2 KB, nothing written outside ``--out``, nothing left in it on exit 2,
no temporary file left, ``--timeout T`` honoured within T + 2 s.

Unlike a test, a failing example does not stop the run: it is recorded (arguments and the first lines
of the assertion) and the run goes on, so the result counts every failure found.

Run::

    /work/venv/bin/python benchmarks/fuzz.py --examples 10000                # every kind
    /work/venv/bin/python benchmarks/fuzz.py --kinds specs,urdf --examples 2000 --max-seconds 600

Writes ``benchmarks/results/fuzz.json`` (``--out``): per kind, examples tried, seconds, examples per
second, failures, how far the examples got (``stages``: refused / planner / output / failed; the
share that reached a planner), their labels (good / bad / unknown), edits, and up to 20 failing
examples.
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

from hypothesis import HealthCheck, given, seed, settings  # noqa: E402

import strategies  # noqa: E402
from fuzzlib import Sandbox  # noqa: E402

KINDS = {"specs": strategies.spec_case, "pddl": strategies.pddl_case, "urdf": strategies.urdf_case,
         "cli": strategies.cli_case}
RESULTS = ROOT / "benchmarks" / "results" / "fuzz.json"


class _Stop(Exception):
    """Raised inside the property to end a kind's run when its time budget is spent."""


def fuzz_kind(kind: str, examples: int, max_seconds: float | None, rng_seed: int, box: Sandbox) -> dict:
    """Run up to ``examples`` examples of one kind (or until ``max_seconds``); never stops on a failure."""
    tried, failures = 0, []
    counts = strategies.Tally()
    start = time.perf_counter()

    @seed(rng_seed)
    @settings(max_examples=examples, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck))
    @given(case=KINDS[kind]())
    def prop(case):
        nonlocal tried
        if max_seconds is not None and time.perf_counter() - start > max_seconds:
            raise _Stop
        tried += 1
        counts.labels[case.label] += 1
        counts.edits[case.mutation or "none"] += 1
        try:
            counts.stages[strategies.run_case(box, case).stage] += 1
        except AssertionError as err:
            counts.stages["failed invariant"] += 1
            failures.append({"argv": [a[:200] for a in case.argv], "error": str(err)[:1500]})
        except Exception as err:  # the harness itself failed on this input: counted, the run goes on
            failures.append({"argv": [a[:200] for a in case.argv],
                             "error": f"harness: {type(err).__name__}: {str(err)[:1500]}"})

    try:
        prop()
    except _Stop:
        pass
    elapsed = time.perf_counter() - start
    return {"kind": kind, "examples": tried, "seconds": round(elapsed, 1),
            "examples_per_s": round(tried / elapsed, 2) if elapsed > 0 else None,
            "failures": len(failures), "planner_share": round(counts.share("planner"), 3),
            "stages": dict(counts.stages), "labels": dict(counts.labels), "edits": dict(counts.edits),
            "failing_examples": failures[:20]}


def print_headline(result: dict) -> None:
    print(f"{'kind':<6} {'examples':>9} {'seconds':>8} {'per s':>7} {'failures':>9} {'planner':>8}")
    for r in result["kinds"]:
        print(f"{r['kind']:<6} {r['examples']:>9} {r['seconds']:>8.1f} {r['examples_per_s'] or 0:>7.2f} "
              f"{r['failures']:>9} {r['planner_share']:>8.0%}")
    for r in result["kinds"]:
        for f in r["failing_examples"][:3]:
            print(f"  {r['kind']}: vkc-up {' '.join(f['argv'])[:200]}\n    {f['error'].splitlines()[0][:300]}")


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--examples", type=int, default=10000, help="examples per input kind (default 10000)")
    parser.add_argument("--kinds", default=",".join(KINDS), help=f"comma-separated, of {', '.join(KINDS)}")
    parser.add_argument("--max-seconds", type=float, default=None, help="time budget per kind (default none)")
    parser.add_argument("--seed", type=int, default=0, help="Hypothesis seed (default 0)")
    parser.add_argument("--out", default=str(RESULTS), help=f"result JSON (default {RESULTS.relative_to(ROOT)})")
    parser.add_argument("--merge", action="store_true",
                        help="keep the rows of other kinds already in --out (run the kinds one at a time)")
    args = parser.parse_args(argv)
    kinds = [k.strip() for k in args.kinds.split(",") if k.strip()]
    unknown = [k for k in kinds if k not in KINDS]
    if unknown:
        parser.error(f"unknown kind(s) {', '.join(unknown)}; expected some of {', '.join(KINDS)}")
    box = Sandbox()
    try:
        rows = [fuzz_kind(k, args.examples, args.max_seconds, args.seed, box) for k in kinds]
    finally:
        box.close()
    machine = {"cpus": os.cpu_count(), "load_avg": os.getloadavg(), "python": platform.python_version()}
    for row in rows:
        row.update(requested=args.examples, max_seconds=args.max_seconds, seed=args.seed, load_avg=machine["load_avg"])
    if args.merge and Path(args.out).is_file():
        kept = [r for r in json.loads(Path(args.out).read_text()).get("kinds", []) if r["kind"] not in kinds]
        rows = sorted(kept + rows, key=lambda r: list(KINDS).index(r["kind"]))
    result = {"machine": machine, "kinds": rows}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print_headline(result)
    return result


if __name__ == "__main__":
    main()
