"""``vkc-up chain``: write the virtual kinematic chain of a robot (and a grasped object) as one URDF.

Examples::

    vkc-up chain --robot panda --out out/robot_vkc.urdf
    vkc-up chain --robot my_arm.urdf --ee tool_link --out out/arm_vkc.urdf
    vkc-up chain --robot husky_ur5e --object urdf/cabinet.urdf --attach cabinet_handle_link \\
        --grasp -0.2 0 0 0 0 0 1 --object-pose 0 -2.3 0 0 0 -0.7071 0.7071 \\
        --object-q cabinet_cabinet_door_joint=-0.3 --out out/cabinet_vkc.urdf

The URDF has root link ``world`` (load it with ``useFixedBase=True``): virtual base (prismatic x,
prismatic y, revolute yaw) -> robot -> end-effector -> attachment joint (at the grasp transform) ->
the object's chain inverted at the attach link (Eq. 1). Beside it (``--map``, default the same name
with ``.json``; never the URDF itself, nor an existing file that is not a joint map) goes the joint map: each VKC joint -> the robot / object joint it stands for, with
``q_vkc = sign * q_source + offset`` (object joints on the inverted path have sign -1), and each link
-> its owner. Without ``--object`` the robot alone is written on its virtual base. Without ``--grasp``
the attachment keeps the relative pose of the given robot and object states.

``--robot`` is a shipped robot name or a robot file (YAML): the chain is built from its planning
tree (joints outside the group held), with its end-effector link, base height and home posture
(``--robot-q`` on top). A bare URDF has no such description: give its end-effector with ``--ee``.
"""

from __future__ import annotations

import argparse
import math

from vkc_up.commands._common import emit_json

#: The one-line help ``vkc-up --help`` lists (read without calling :func:`register`).
HELP = "write a robot(+object) virtual kinematic chain as one URDF plus a joint map"


def _assignments(items: list[str] | None, flag: str) -> dict[str, float]:
    from vkc_up.errors import KinematicsError, brief

    out: dict[str, float] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise KinematicsError(f"{flag} expects JOINT=VALUE, got {brief(item)}")
        try:
            out[name] = float(value)
        except ValueError:
            raise KinematicsError(f"{flag} {brief(item)}: {brief(value)} is not a number") from None
        if not math.isfinite(out[name]):
            raise KinematicsError(f"{flag} {brief(item)}: the value must be finite")
    return out


def _check_numbers(args: argparse.Namespace) -> None:
    """Every number finite; the quaternions of ``--grasp`` and ``--object-pose`` of unit length (a
    non-unit quaternion is not a rotation, and normalising it silently would hide a typo)."""
    from vkc_up.errors import KinematicsError

    if args.grasp is not None and args.object is None:
        raise KinematicsError("--grasp needs --object")
    for flag, values in (("--grasp", args.grasp), ("--object-pose", args.object_pose), ("--base", args.base),
                         ("--axis", args.axis)):
        if values is not None and not all(math.isfinite(v) for v in values):
            raise KinematicsError(f"{flag}: every number must be finite, got {' '.join(map(str, values))}")
    for flag, pose in (("--grasp", args.grasp), ("--object-pose", args.object_pose)):
        if pose is None:
            continue
        norm = math.sqrt(sum(v * v for v in pose[3:]))
        if norm == 0:
            raise KinematicsError(f"{flag}: the quaternion QX QY QZ QW is zero")
        if abs(norm - 1.0) > 1e-3:
            raise KinematicsError(f"{flag}: the quaternion QX QY QZ QW is not of unit length (norm {norm:.4g})")


def _pose7(values: list[float] | None):
    if values is None:
        return None
    return (tuple(values[:3]), tuple(values[3:]))


def _robot(args: argparse.Namespace, robot_q: dict[str, float]) -> dict:
    """The robot keywords of :func:`~vkc_up.kinematics.export.export_chain` for ``--robot``: from the
    robot description a shipped name or robot file gives, else the URDF with ``--ee`` (no default)."""
    from pathlib import Path

    from vkc_up.robots import load_robot, shipped_robots

    if args.robot in shipped_robots() or Path(args.robot).suffix.lower() in (".yaml", ".yml"):
        robot = load_robot(args.robot)
        return {"robot": robot.planning_tree(), "ee_link": args.ee or robot.ee_link,
                "base": robot.base_options(), "robot_q": {**robot.home, **robot_q}}
    return {"robot": args.robot, "ee_link": args.ee, "robot_q": robot_q}


def run(args: argparse.Namespace) -> int:
    from vkc_up.kinematics.export import export_chain, joint_map_path

    _check_numbers(args)
    vkc, jm = export_chain(
        out=args.out,
        **_robot(args, _assignments(args.robot_q, "--robot-q")),
        object=args.object,
        attach=args.attach,
        grasp=_pose7(args.grasp),
        object_pose=_pose7(args.object_pose),
        object_q=_assignments(args.object_q, "--object-q"),
        base_pose=tuple(args.base),
        object_name=args.name,
        prefix=args.prefix,
        joint_type=args.joint_type,
        axis=tuple(args.axis),
        map_path=args.map,
        force=args.force,
    )
    map_path = str(joint_map_path(args.out, args.map))
    summary = {
        "urdf": str(args.out),
        "map": map_path,
        "root_link": jm.root_link,
        "ee_link": jm.ee_link,
        "tip_link": jm.tip_link,
        "dof": len(jm.joint_names),
        "joint_names": jm.joint_names,
        "signs": {n: e.sign for n, e in jm.joints.items() if e.sign != 1},
    }
    if args.json:
        emit_json(summary)
    else:
        print(f"wrote {args.out} ({len(vkc.tree.links)} links, {summary['dof']} DoF, tip {jm.tip_link})")
        print(f"wrote {map_path}")
        for n in jm.joint_names:
            e = jm.joints[n]
            print(f"  {n}: {e.owner} {e.source} sign {e.sign:+d}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "chain", help=HELP,
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("--robot", default="husky_ur5e", metavar="NAME|FILE",
                   help="shipped robot name, robot file (YAML) or robot URDF (default husky_ur5e)")
    p.add_argument("--object", metavar="OBJECT.urdf", help="object URDF to attach")
    p.add_argument("--attach", metavar="LINK", help="the object's attach link (required with --object)")
    p.add_argument("--grasp", type=float, nargs=7, metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"),
                   help="attach link -> end-effector transform (default: keep the current relative pose)")
    p.add_argument("--object-pose", type=float, nargs=7, metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"),
                   help="world pose of the object's root link (default: identity)")
    p.add_argument("--object-q", action="append", metavar="JOINT=VALUE", help="object joint value (repeatable)")
    p.add_argument("--robot-q", action="append", metavar="JOINT=VALUE", help="robot joint value (repeatable)")
    p.add_argument("--base", type=float, nargs=3, default=(0.0, 0.0, 0.0), metavar=("X", "Y", "YAW"),
                   help="virtual base pose (default 0 0 0)")
    p.add_argument("--ee", metavar="LINK",
                   help="robot end-effector link (default: the robot description's; required for a URDF)")
    p.add_argument("--name", metavar="NAME", help="object name in the joint map (default: its <robot name>)")
    p.add_argument("--prefix", metavar="PREFIX", help="prefix for the object's link and joint names")
    p.add_argument("--joint-type", choices=("fixed", "revolute", "prismatic"), default="fixed",
                   help="attachment joint type (default fixed)")
    p.add_argument("--axis", type=float, nargs=3, default=(0.0, 0.0, 1.0), metavar=("X", "Y", "Z"),
                   help="axis of a revolute / prismatic attachment, in the attach link frame (default 0 0 1)")
    p.add_argument("--out", required=True, metavar="VKC.urdf", help="VKC URDF to write")
    p.add_argument("--map", metavar="MAP.json", help="joint map to write (default: --out with .json)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing --out that is not a chain URDF vkc-up wrote")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)
