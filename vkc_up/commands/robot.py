"""``vkc-up robot check ROBOT``: load a robot file, print what vkc_up makes of it, draw it at home.

Examples::

    vkc-up robot check panda                       # a shipped robot
    vkc-up robot check my_robot.yaml --out out/    # also writes out/<name>_home.png

Printed: degrees of freedom (virtual base + group), the group's joints with limits, the joints held
fixed and at what value, the end-effector and tool frame, the hand (joints open / closed, contact
links, opening width), the reach model (TCP distance from the base axis per height band), the
warnings of the robot file's SRDF (skipped elements, unused groups that do not fit), the
self-collision of every posture the demo may ask for (home, every named configuration, the hand open
and closed) against the allowed-collision matrix the demo builds, and a one-line count of the disabled
pairs by reason (each pair with ``--verbose`` and in ``--json``). A robot file that does not load exits
with code 2 and one line on stderr, and nothing is written; a posture in self-collision exits 1 and
lists the pairs with their depth.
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


def _contacts_text(contacts) -> str:
    from vkc_up.motion.world import describe_contacts

    return "ok" if not contacts else "IN SELF-COLLISION: " + describe_contacts(
        [_robot_names(c) for c in contacts], limit=5)


def _robot_names(c):
    """A contact whose links print as their robot link names."""
    from dataclasses import replace

    return replace(c, a=c.a.link, b=c.b.link)


def _hand_line(robot) -> str | None:
    h = robot.hand
    if h is None:
        return None
    fmt = lambda values: ", ".join(f"{n} = {v:g}" for n, v in values.items())  # noqa: E731
    return (f"hand: open {{{fmt(h.open)}}}, closed {{{fmt(h.closed)}}}, width {h.width:.3f} m; "
            f"contact links: {', '.join(h.contact_links)}")


def report(robot, reach, pairs, checks=None, verbose: bool = False) -> str:
    """The text ``robot check`` prints (``checks``: posture -> contacts, from :func:`self_checks`)."""
    lines = [f"robot {robot.name} ({robot.source})",
             f"URDF: {robot.urdf if robot.urdf is not None else robot.tree.source}",
             f"DoF: {robot.dof} (virtual base x, y, yaw on {robot.base.link} at z {robot.base.z:g} m"
             f" + {len(robot.group)} group joints)",
             "group:", *_joint_lines(robot)]
    if robot.held:
        lines.append("held fixed: " + ", ".join(f"{n} = {v:g}" for n, v in robot.held.items()))
    if robot.tree.mimic_joint_names:
        lines.append("mimic joints (follow their drivers): " + ", ".join(
            f"{n} = {robot.tree.joints[n].mimic.multiplier:g} * {robot.tree.joints[n].mimic.joint}"
            for n in robot.tree.mimic_joint_names))
    if robot.base.replaces:
        lines.append("replaced by the virtual base: " + ", ".join(robot.base.replaces))
    lines.append(f"end-effector: {robot.ee_link}; tool: {_tool_text(robot)}")
    hand = _hand_line(robot)
    if hand is not None:
        lines.append(hand)
    if robot.configurations:
        lines.append("configurations: " + ", ".join(robot.configurations))
    lines.append(reach.summary())
    lines.extend(f"warning: {w}" for w in robot.warnings)
    counts: dict[str, int] = {}
    for p in pairs:
        counts[p.reason.split(":")[0]] = counts.get(p.reason.split(":")[0], 0) + 1
    lines.append(f"disabled collision pairs: {len(pairs)} ("
                 + ", ".join(f"{k} {v}" for k, v in counts.items()) + ")"
                 + ("" if verbose else "; --verbose lists them"))
    if verbose:
        lines.extend(f"  {p.link1} - {p.link2}: {p.reason}" for p in pairs)
    for name, contacts in (checks or {}).items():
        lines.append(f"self-collision at {name}: {_contacts_text(contacts)}")
    return "\n".join(lines)


def self_checks(robot) -> dict[str, list]:
    """``{posture: contacts}``: home, every configuration, and the hand open and closed (at home)."""
    from vkc_up.motion.self_collision import posture_collisions

    postures = {"home": dict(robot.home), **{f"configuration {n}": q for n, q in robot.configurations.items()}}
    out = posture_collisions(robot, postures)
    if robot.hand is not None:
        for label, values in (("hand open", robot.hand.open), ("hand closed", robot.hand.closed)):
            out[label] = posture_collisions(robot, {label: robot.home}, held=values)[label]
    return out


def render_home(robot, path: Path, width: int = 640, height: int = 480) -> Path:
    """Draw the robot at home on its virtual base at the origin (PyBullet DIRECT, TinyRenderer) as PNG."""
    import numpy as np
    import pybullet as pb
    import pybullet_data
    from PIL import Image

    from vkc_up.atomic_io import atomic_target
    from vkc_up.motion.world import c_output_silenced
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
            with c_output_silenced():
                pb.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=cid)
                body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)
        q = {**vkc.q, **vkc.tree.mimic_values(vkc.q)}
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
    checks = self_checks(robot)
    problems = {k: v for k, v in checks.items() if v}
    picture = None
    if args.out is not None:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        picture = render_home(robot, out / f"{robot.name}_home.png")
    if args.json:
        h = robot.hand
        emit_json({"robot": robot.name, "source": robot.source, "dof": robot.dof, "group": list(robot.group),
                   "ee_link": robot.ee_link, "tcp": robot.tool.tcp[:3, 3].tolist(),
                   "approach": list(robot.tool.approach), "max_reach": reach.max_reach,
                   "mimic": {n: robot.tree.joints[n].mimic.joint for n in robot.tree.mimic_joint_names},
                   "hand": None if h is None else {"joints": list(h.joints), "open": dict(h.open),
                                                   "closed": dict(h.closed), "contact_links": list(h.contact_links),
                                                   "width": h.width},
                   "warnings": list(robot.warnings),
                   "self_collision": {k: [[c.a.link, c.b.link, c.distance] for c in v] for k, v in checks.items()},
                   "disabled_pairs": [[p.link1, p.link2, p.reason] for p in pairs],
                   "picture": None if picture is None else str(picture), "ok": not problems})
    else:
        print(report(robot, reach, pairs, checks, verbose=args.verbose))
        if picture is not None:
            print(f"picture: {picture}")
        if problems:
            print(f"problems: the demo would stop on {len(problems)} posture(s): " + "; ".join(
                f"{k}: {_contacts_text(v)}" for k, v in problems.items()))
    return 1 if problems else 0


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
    c.add_argument("--verbose", action="store_true", help="list every disabled collision pair")
    c.set_defaults(func=_check, uses_physics=True)  # renders with PyBullet: its banner silenced
