"""The ``hand`` section of a robot file: gripper joints with open / closed values, contact links, width.

::

    hand:
      end_effector: hand            # an SRDF end_effector: its group's joints and links
      open: open                    # an SRDF group state of that group (default: open), or joint values
      closed: close                 # likewise (default: close, closed)
      joints: [finger_joint1]       # instead of end_effector: the gripper joints (then open / closed
                                    # are joint values; default: the joints' upper / lower limits)
      contact: [leftfinger, rightfinger, hand]   # links that may touch a grasped object (default: the
                                    # end effector group's links and the links under them, else the
                                    # links the joints move + ee_link)
      width: 0.08                   # opening width, m (default: estimated, :func:`opening_width`)

The gripper joints are outside the planning group but are joints of the VKC: they start at ``start``
(else at ``open``), a grasp stage closes them onto the object and a release opens them
(:mod:`vkc_up.motion.kinds.fingers`), and ``robot check`` checks the hand open and closed for
self-collision. Mimic joints of the gripper (a
second finger) follow their driver and are not listed.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vkc_up.errors import brief
from vkc_up.kinematics.tree import KinematicTree
from vkc_up.robots import schema
from vkc_up.robots.model import Hand, ToolFrame
from vkc_up.robots.schema import Where
from vkc_up.robots.srdf import Srdf, group_joints, usable_states

#: Group-state names taken for the open / closed hand when the file names none.
OPEN_NAMES = ("open", "opened")
CLOSED_NAMES = ("close", "closed")


def links_moved_by(tree: KinematicTree, joints: tuple[str, ...]) -> list[str]:
    """The links the ``joints`` move (with their mimic followers): the fingers of gripper joints."""
    out: list[str] = []
    for name in (*joints, *tree.mimic_joint_names):
        j = tree.joints[name]
        if name in joints or j.mimic.joint in joints:
            out.extend(n for n in tree.subtree_links(j.child) if n not in out)
    return out


def _state(value: Any, names: tuple[str, ...], states: Mapping[str, Mapping[str, float]], joints: tuple[str, ...],
           default: Mapping[str, float], where: Where) -> dict[str, float]:
    if value is None:
        value = next((n for n in names if n in states), None)
        if value is None:
            return dict(default)
    if isinstance(value, str):
        if value not in states:
            raise where.error(f"names group state {brief(value)}, which is none of the hand's "
                              f"({', '.join(states) or 'none'})")
        values = dict(states[value])
    else:
        values = schema.joint_values(value, where)
    for n in values:
        if n not in joints:
            raise (where / n).error(f"joint {brief(n)} is not a hand joint ({', '.join(joints)})")
    return {n: values.get(n, default[n]) for n in joints}


def _srdf_hand(name: str, srdf: Srdf | None, tree: KinematicTree, where: Where):
    """(joints, links, states) of the SRDF end effector ``name``."""
    if srdf is None:
        raise where.error(f"names SRDF end effector {brief(name)} but the robot file has no srdf")
    ee = next((e for e in srdf.end_effectors if e.name == name), None)
    if ee is None:
        raise where.error(f"end effector {brief(name)} is none of the SRDF's "
                          f"({', '.join(e.name for e in srdf.end_effectors) or 'none'})")
    joints = group_joints(srdf, ee.group, tree)
    links = [m.names[0] for m in srdf.groups[ee.group].members if m.kind == "link"]
    states = {s.name: s.as_dict() for s in usable_states(srdf, tree) if s.group == ee.group}
    return joints, links, states


def opening_width(tree: KinematicTree, tool: ToolFrame, ee_link: str, q: Mapping[str, float],
                  contact: list[str], links: list[str]) -> float:
    """The opening (m) of the hand at ``q`` (open): the free width between the ``contact`` links'
    collision geometry either side of the TCP (:func:`~vkc_up.robots.hand_geometry.finger_gap`);
    when one side has none there, the spread of the finger ``links``' frame origins along the
    closing axis (two parallel fingers whose frames sit on their pads)."""
    from vkc_up.robots.hand_geometry import finger_gap

    gap = finger_gap(tree, tool, ee_link, q, contact)
    if gap is not None:
        return gap
    poses = tree.fk(q)
    tcp = poses[ee_link] @ tool.tcp
    axis = tcp[:3, :3] @ np.asarray(tool.closing, dtype=float)
    along = [float(axis @ (poses[n][:3, 3] - tcp[:3, 3])) for n in links]
    return max(along) - min(along) if along else 0.0


def read_hand(value: Any, tree: KinematicTree, srdf: Srdf | None, group: tuple[str, ...], ee_link: str,
              tool: ToolFrame, where: Where) -> Hand | None:
    """The :class:`~vkc_up.robots.model.Hand` of the ``hand`` section, or None without one."""
    if value is None:
        return None
    m = schema.mapping(value, where, schema.HAND_KEYS)
    if ("end_effector" in m) == ("joints" in m):
        raise where.error("give one of end_effector (an SRDF end effector) or joints (the gripper joints)")
    states: dict[str, dict[str, float]] = {}
    links: list[str] = []
    if "end_effector" in m:
        joints, links, states = _srdf_hand(schema.string(m["end_effector"], where / "end_effector"), srdf,
                                           tree, where / "end_effector")
    else:
        joints = schema.names(m["joints"], where / "joints")
    for j in joints:
        if j not in tree.joints or not tree.joints[j].movable or tree.joints[j].mimic is not None:
            raise (where / "joints").error(f"{brief(j)} is not an independent movable joint of the URDF")
        if j in group:
            raise (where / "joints").error(f"joint {j!r} is in the planning group")
    if not joints:
        raise where.error("the hand has no movable joint")
    upper = {j: tree.joints[j].upper if tree.joints[j].upper is not None else 0.0 for j in joints}
    lower = {j: tree.joints[j].lower if tree.joints[j].lower is not None else 0.0 for j in joints}
    opened = _state(m.get("open"), OPEN_NAMES, states, joints, upper, where / "open")
    closed = _state(m.get("closed"), CLOSED_NAMES, states, joints, lower, where / "closed")
    moved = links_moved_by(tree, joints)
    if "contact" in m:
        contact = list(schema.names(m["contact"], where / "contact"))
        for n in contact:
            if n not in tree.links:
                raise (where / "contact").error(f"link {brief(n)} is not a link of the URDF")
    else:
        # the group's links carry the fingers below them (TIAGo's Hey5 fingers are links under its
        # palm that the hand joints do not drive): a link's subtree is part of the hand
        under = [n for link in links for n in tree.subtree_links(link)]
        named = list(dict.fromkeys([*links, *under, *moved])) if links else [*moved, ee_link]
        contact = [n for n in named if tree.links[n].collisions] or [ee_link]
    fingers = [n for n in contact if n in moved and tree.links[n].collisions]
    width = (schema.number(m["width"], where / "width", positive=True) if "width" in m
             else opening_width(tree, tool, ee_link, opened, contact, fingers))
    return Hand(tuple(joints), opened, closed, tuple(contact), width)
