"""CPU time of the motion session's chain changes: attach and detach on the arena.

One :class:`~vkc_up.motion.session.MotionSession` of the arena task; ``--rounds`` times the cycle of
the tool-use task (pick the stick, pick the cube through it, put the cube down, put the stick down),
each attach and detach timed on its own (process CPU time, so the machine's load inflates it less
than the wall clock). Prints the session's build time and the median attach and detach.

Example::

    python benchmarks/chain_changes.py --rounds 5
"""

from __future__ import annotations

import argparse
import statistics
import time


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="attach / detach cycles (default 5)")
    args = ap.parse_args(argv)
    from vkc_up.motion.session import MotionSession
    from vkc_up.scene.generators import arena

    task = arena()
    t0 = time.process_time()
    session = MotionSession(task)
    build = time.process_time() - t0
    times: dict[str, list[float]] = {"attach": [], "detach": []}
    cycle = [("attach", "stick0"), ("attach", "marker0"), ("detach", "marker0"), ("detach", "stick0")]
    try:
        for _ in range(max(1, args.rounds)):
            for action, name in cycle:
                t = time.process_time()
                getattr(session, action)(name)
                times[action].append(time.process_time() - t)
    finally:
        session.close()
    med = {k: 1000 * statistics.median(v) for k, v in times.items()}
    print(f"session build {build:.2f} s CPU; attach median {med['attach']:.1f} ms, detach median "
          f"{med['detach']:.1f} ms ({len(times['attach'])} each)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
