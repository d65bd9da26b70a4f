"""Cost of one IK evaluation (the end effector's pose and Jacobian) on the arena's VKC body, three ways.

* ``pybullet``: what the DLS iteration did before the serial chain: set the joints in PyBullet, read
  the link's frame, the Jacobian from PyBullet's link frames (:class:`vkc_up.motion.ik.Jacobian`);
* ``chain``: :class:`vkc_up.kinematics.serial.SerialChain` built from the body's PyBullet frames
  (:func:`vkc_up.motion.body_chain.body_chain`), as the IK evaluates it now;
* ``tree``: the numpy :class:`~vkc_up.kinematics.tree.KinematicTree` (``link_pose`` + ``jacobian``).

The body is husky_ur5e's VKC holding the arena's stick (10 joints), on random configurations;
the three are measured alternately in one process (medians of ``--repeats`` blocks), with the largest
disagreement of the chain with PyBullet's frames and the tree's Jacobian. Results go to
``results/ik_chain.json``.

Run: ``python benchmarks/ik_chain.py [--n 2000] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from vkc_up.kinematics import VirtualKinematicChain, se3
from vkc_up.kinematics.models import husky_ur5e, stick
from vkc_up.kinematics.models.husky_ur5e import EE_LINK, HOME
from vkc_up.motion.body_chain import base_frame, body_chain
from vkc_up.motion.ik import Jacobian
from vkc_up.motion.world import World

RESULTS = Path(__file__).resolve().parent / "results" / "ik_chain.json"


def _vkc_body(world: World, folder: Path):
    s = stick()
    v = VirtualKinematicChain(husky_ur5e(), ee_link=EE_LINK, robot_q=HOME)
    v.add_object("stick", s.tree, pose=se3.pose_to_matrix([0.8, 0.5, 0.8], [0, 0, 0, 1]))
    v.attach("stick", s.attach_link, grasp=(s.grasp_xyz, s.grasp_quat))
    v.to_urdf(folder / "vkc.urdf")
    return v, world.add_urdf("vkc", str(folder / "vkc.urdf"))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=2000, help="configurations per block")
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp, World() as world:
        v, body = _vkc_body(world, Path(tmp))
        names = list(body.joints)
        link_name = v.tree.leaf_links[-1]
        link = body.link_index[link_name]
        lo, hi = np.array([body.limits[n] for n in names]).T
        Q = np.random.default_rng(0).uniform(np.maximum(lo, -3), np.minimum(hi, 3), (args.n, len(names)))
        chain, base, jac = body_chain(world, body, link, names), base_frame(world, body), Jacobian(world, body, link, names)

        def pybullet():
            for q in Q:
                world.set_q_array(body, names, q)
                world.link_pose(body, link)
                jac()

        def chained():
            for q in Q:
                chain.pose_and_jacobian(q, base)

        def tree():
            for q in Q:
                d = dict(zip(names, q))
                v.tree.link_pose(link_name, d, base)
                v.tree.jacobian(link_name, d, names, base)

        ways = {"pybullet": pybullet, "chain": chained, "tree": tree}
        times: dict[str, list[float]] = {k: [] for k in ways}
        load = os.getloadavg()[0]
        for _ in range(args.repeats):
            for k, f in ways.items():
                t0 = time.process_time()
                f()
                times[k].append((time.process_time() - t0) / args.n * 1e6)
        pos_err = jac_err = 0.0
        for q in Q[:200]:
            world.set_q_array(body, names, q)
            pos, orn = world.link_pose(body, link)
            pose, j = chain.pose_and_jacobian(q, base)
            pos_err = max(pos_err, float(np.abs(pose - se3.pose_to_matrix(pos, orn)).max()))
            jac_err = max(jac_err, float(np.abs(j - v.tree.jacobian(link_name, dict(zip(names, q)), names, base)).max()))
    result = {"joints": len(names), "n": args.n, "repeats": args.repeats, "load": load,
              "cpu_us_per_evaluation": {k: statistics.median(t) for k, t in times.items()},
              "chain_vs_pybullet_pose": pos_err, "chain_vs_tree_jacobian": jac_err}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
