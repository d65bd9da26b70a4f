"""The long profile of issue 24's fuzz families: special files, huge inputs, signals, concurrent runs.

Draws fresh random examples (Hypothesis, not derandomised) from ``tests/fuzz/hostile_cases.py`` and
checks the same invariants as the tests (``tests/fuzz/test_fuzz_hostile.py``); a failing example is
recorded and the run goes on, so the result counts every failure found.

Run::

    python benchmarks/fuzz_hostile.py --families special,huge,concurrent --examples 2000
    python benchmarks/fuzz_hostile.py --families signals --examples 2000 --jobs 3

``--jobs N`` runs N processes side by side, each with its own seed (``--seed`` + i) and its share of
the examples, and adds their counts up: a signals example mostly waits (for the run's start-up and its
random delay), so several at once cover more examples per hour on the same cores.

Writes ``benchmarks/results/fuzz_hostile_<families>.json`` (``--out``): per family, examples tried,
seconds, examples per second, failures and up to 20 failing examples.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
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


def run_shards(families: list[str], args) -> list[dict]:
    """``args.jobs`` copies of this script, each on its share of ``args.examples`` with its own seed;
    one result per family with the shards' counts summed and the run's wall time."""
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="vkc_fuzz_shards_") as tmp:
        procs, outs = [], []
        for i in range(args.jobs):
            share = args.examples // args.jobs + (1 if i < args.examples % args.jobs else 0)
            outs.append(Path(tmp) / f"shard{i}.json")
            cmd = [sys.executable, __file__, "--families", ",".join(families), "--examples", str(share),
                   "--seed", str(args.seed + i), "--out", str(outs[-1])]
            if args.max_seconds is not None:
                cmd += ["--max-seconds", str(args.max_seconds)]
            procs.append(subprocess.Popen(cmd))
        for proc in procs:
            proc.wait()
        shards = [json.loads(o.read_text())["families"] for o in outs if o.exists()]
    elapsed = time.perf_counter() - start
    merged = []
    for k, family in enumerate(families):
        rs = [s[k] for s in shards]
        tried = sum(r["examples"] for r in rs)
        merged.append({"family": family, "examples": tried, "seconds": round(elapsed, 1),
                       "examples_per_s": round(tried / elapsed, 2) if elapsed > 0 else None,
                       "failures": sum(r["failures"] for r in rs),
                       "failing_examples": [f for r in rs for f in r["failing_examples"]][:20],
                       "shards": [{"seed": args.seed + i, "examples": r["examples"], "failures": r["failures"]}
                                  for i, r in enumerate(rs)]})
    if len(shards) < args.jobs:
        raise SystemExit(f"fuzz_hostile: {args.jobs - len(shards)} of {args.jobs} shards wrote no result")
    return merged


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--families", default=",".join(hostile_cases.FAMILIES),
                    help=f"comma-separated, of {', '.join(hostile_cases.FAMILIES)}")
    ap.add_argument("--examples", type=int, default=2000)
    ap.add_argument("--max-seconds", type=float, default=None, help="time budget per family")
    ap.add_argument("--seed", type=int, default=24)
    ap.add_argument("--out", default=None)
    ap.add_argument("--jobs", type=int, default=1, help="processes side by side (seeds --seed, --seed + 1, ...)")
    args = ap.parse_args()
    families = [f for f in args.families.split(",") if f]
    if args.jobs > 1:
        results = run_shards(families, args)
    else:
        box = Sandbox()
        results = []
        try:
            for family in families:
                results.append(fuzz_family(family, args.examples, args.max_seconds, args.seed, box))
        finally:
            box.close()
    for r in results:
        print(f"{r['family']}: {r['examples']} examples in {r['seconds']} s, {r['failures']} invariant failures",
              flush=True)
    out = Path(args.out) if args.out else ROOT / "benchmarks" / "results" / f"fuzz_hostile_{'_'.join(families)}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()
    out.write_text(json.dumps({"machine": platform.platform(), "cpus": os.cpu_count(),
                               "load_average": [round(x, 2) for x in load], "seed": args.seed,
                               "families": results}, indent=2) + "\n")
    return 0 if all(r["failures"] == 0 for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
