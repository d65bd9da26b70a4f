"""``vkc-up robot check ROBOT``: load a robot file, print what vkc_up makes of it, draw it at home.

Examples::

    vkc-up robot check panda                       # a shipped robot
    vkc-up robot check my_robot.yaml --out out/    # also writes out/<name>_home.png

Printed: degrees of freedom (virtual base + group), the group's joints with limits, the joints held
fixed and at what value, the end-effector and tool frame, the reach model (TCP distance from the base
axis per height band), and the self-collision pairs that are disabled and why (SRDF
``disable_collisions`` with their reasons, links joined rigidly, adjacent links). A robot file that
does not load exits with code 2 and one line on stderr, and nothing is written.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from vkc_up.commands._common import emit_json, positive_int

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "check a robot file (URDF + SRDF + group, tool frame, base)"


def _tool_text(robot) -> str:
    xyz = robot.tool.tcp[:3, 3]
    return (f"TCP at ({xyz[0]:.3f}, {xyz[1]:.3f}, {xyz[2]:.3f}) m in {robot.ee_link}, "
            f"approach {tuple(round(v, 3) for v in robot.tool.approach)}, "
            f"closing {tuple(round(v, 3) for v in robot.tool.closing)}")


def _joint_lines(robot) -> list[str]:
    lines = []
    for name in robot.group:
        j = robot.tree.joints[name]
        lo = "-inf" if j.lower is None else f"{j.lower:.3f}"
        hi = "inf" if j.upper is None else f"{j.upper:.3f}"
        lim = robot.rate_limits(name)
        vel = lim.velocity if lim.velocity is not None else j.velocity
        lines.append(f"  {name} [{lo}, {hi}] home {robot.home[name]:.4f}"
                     + (f" velocity {vel:g}" if vel else ""))
    return lines


def report(robot, reach, pairs) -> str:
    """The text ``robot check`` prints."""
    lines = [f"robot {robot.name} ({robot.source})",
             f"URDF: {robot.urdf if robot.urdf is not None else robot.tree.source}",
             f"DoF: {robot.dof} (virtual base x, y, yaw on {robot.base.link} at z {robot.base.z:g} m"
             f" + {len(robot.group)} group joints)",
             "group:", *_joint_lines(robot)]
    if robot.held:
        lines.append("held fixed: " + ", ".join(f"{n} = {v:g}" for n, v in robot.held.items()))
    if robot.base.replaces:
        lines.append("replaced by the virtual base: " + ", ".join(robot.base.replaces))
    lines.append(f"end-effector: {robot.ee_link}; tool: {_tool_text(robot)}")
    if robot.configurations:
        lines.append("configurations: " + ", ".join(robot.configurations))
    lines.append(reach.summary())
    counts: dict[str, int] = {}
    for p in pairs:
        counts[p.reason.split(":")[0]] = counts.get(p.reason.split(":")[0], 0) + 1
    lines.append(f"disabled collision pairs: {len(pairs)} ("
                 + ", ".join(f"{k} {v}" for k, v in counts.items()) + ")")
    lines.extend(f"  {p.link1} - {p.link2}: {p.reason}" for p in pairs)
    return "\n".join(lines)


def render_home(robot, path: Path, width: int = 640, height: int = 480) -> Path:
    """Draw the robot at home on its virtual base at the origin (PyBullet DIRECT, TinyRenderer) as PNG."""
    import numpy as np
    import pybullet as pb
    import pybullet_data
    from PIL import Image

    from vkc_up.atomic_io import atomic_target
    from vkc_up.viz.animation import CameraOptions, render_frame

    vkc = robot.vkc()
    points = np.array([T[:3, 3] for T in vkc.fk().values()])
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    size = float(np.max(points.max(axis=0) - points.min(axis=0)))
    cid = pb.connect(pb.DIRECT)
    try:
        with tempfile.TemporaryDirectory(prefix="vkc_robot_") as tmp:
            urdf = Path(tmp) / f"{robot.name}_vkc.urdf"
            vkc.to_urdf(urdf)
            pb.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=cid)
            body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)
        q = vkc.q
        for i in range(pb.getNumJoints(body, physicsClientId=cid)):
            name = pb.getJointInfo(body, i, physicsClientId=cid)[1].decode()
            if name in q:
                pb.resetJointState(body, i, q[name], physicsClientId=cid)
        camera = CameraOptions(width=width, height=height, target=tuple(centre), distance=max(1.5, 1.6 * size),
                               yaw=50.0, pitch=-25.0, caption_height=0)
        frame = render_frame(cid, camera)
    finally:
        pb.disconnect(cid)
    with atomic_target(path) as tmp_path:
        Image.fromarray(frame).save(tmp_path, format="PNG")
    return path


def _check(args: argparse.Namespace) -> int:
    from vkc_up.robots import load_robot
    from vkc_up.robots.pairs import disabled_pairs
    from vkc_up.robots.reach import reach_model

    robot = load_robot(args.robot)
    reach = reach_model(robot, samples=args.samples, seed=args.seed)
    pairs = disabled_pairs(robot)
    picture = None
    if args.out is not None:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        picture = render_home(robot, out / f"{robot.name}_home.png")
    if args.json:
        emit_json({"robot": robot.name, "source": robot.source, "dof": robot.dof, "group": list(robot.group),
                   "ee_link": robot.ee_link, "tcp": robot.tool.tcp[:3, 3].tolist(),
                   "approach": list(robot.tool.approach), "max_reach": reach.max_reach,
                   "disabled_pairs": [[p.link1, p.link2, p.reason] for p in pairs],
                   "picture": None if picture is None else str(picture)})
    else:
        print(report(robot, reach, pairs))
        if picture is not None:
            print(f"picture: {picture}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("robot", help=HELP,
                              description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="robot_command", metavar="ACTION")
    sub.required = True
    c = sub.add_parser("check", help="print DoF, group, tool frame, reach, disabled pairs; draw it at home")
    c.add_argument("robot", metavar="ROBOT", help="a robot file (YAML) or a shipped robot name")
    c.add_argument("--out", metavar="DIR", help="write <DIR>/<name>_home.png")
    c.add_argument("--samples", type=positive_int, default=20000, help="reach model samples (default 20000)")
    c.add_argument("--seed", type=int, default=0, help="reach model seed (default 0)")
    c.add_argument("--json", action="store_true", help="print a JSON summary instead of text")
    c.set_defaults(func=_check, uses_physics=True)  # renders with PyBullet: its banner silenced
