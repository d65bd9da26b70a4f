"""CPU time of the motion session's chain changes: attach and detach on the arena.

One :class:`~vkc_up.motion.session.MotionSession` of the arena task; ``--rounds`` times the cycle of
the tool-use task (pick the stick, pick the cube through it, put the cube down, put the stick down),
each attach and detach timed on its own (process CPU time, so the machine's load inflates it less
than the wall clock). Prints the session's build time and the median attach and detach.

Then the two ways of making the chain body of the robot holding the stick, ``--rounds`` times each
in a world of their own: writing its URDF and ``loadURDF`` (what a pick does for the shipped robots),
and ``createMultiBody`` from the tree (:mod:`vkc_up.motion.tree_body`; for this chain it is not the
body loadURDF makes, see ``tree_body.unsupported``, so the session does not use it: the figure is
what such a chain change would cost in memory).

Example::

    python benchmarks/chain_changes.py --rounds 5
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def _chain_routes(tree, mimic, rounds: int) -> dict[str, float]:
    """Median CPU time (ms) of making the chain body by URDF file and in memory."""
    from vkc_up.kinematics.urdf_io import to_urdf_string
    from vkc_up.motion.world import World

    times: dict[str, list[float]] = {"urdf": [], "memory": []}
    with tempfile.TemporaryDirectory() as folder, World() as world:
        for k in range(rounds):
            t = time.process_time()
            path = Path(folder) / f"vkc_{k}.urdf"
            path.write_text(to_urdf_string(tree, mesh_dir=folder))
            world.add_urdf(f"urdf_{k}", path, mimic=mimic, self_collision=True)
            times["urdf"].append(time.process_time() - t)
            t = time.process_time()
            world.add_tree(f"memory_{k}", tree, mimic=mimic, self_collision=True)
            times["memory"].append(time.process_time() - t)
    return {k: 1000 * statistics.median(v) for k, v in times.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="attach / detach cycles (default 5)")
    args = ap.parse_args(argv)
    from vkc_up.motion.scene_bodies import tree_mimic
    from vkc_up.motion.session import MotionSession
    from vkc_up.scene.generators import arena

    task = arena()
    t0 = time.process_time()
    session = MotionSession(task)
    build = time.process_time() - t0
    times: dict[str, list[float]] = {"attach": [], "detach": []}
    cycle = [("attach", "stick0"), ("attach", "marker0"), ("detach", "marker0"), ("detach", "stick0")]
    rounds = max(1, args.rounds)
    try:
        for _ in range(rounds):
            for action, name in cycle:
                t = time.process_time()
                getattr(session, action)(name)
                times[action].append(time.process_time() - t)
        session.attach("stick0")
        tree = session.vkc.tree
    finally:
        session.close()
    med = {k: 1000 * statistics.median(v) for k, v in times.items()}
    print(f"session build {build:.2f} s CPU; attach median {med['attach']:.1f} ms, detach median "
          f"{med['detach']:.1f} ms ({len(times['attach'])} each)")
    routes = _chain_routes(tree, tree_mimic(tree), rounds)
    print(f"chain body (robot + stick): URDF written and loaded {routes['urdf']:.1f} ms, made in memory "
          f"{routes['memory']:.1f} ms (median of {rounds})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
