"""SRDF (the Semantic Robot Description Format) as MoveIt's setup assistant writes it.

No maintained, pip-installable SRDF parser exists outside ROS (``srdfdom`` ships with ROS only), and
the format is small, so this is a strict parser on lxml. It reads ``group`` (``joint``, ``link``,
``chain base_link / tip_link`` and subgroups ``group``), ``end_effector``, ``disable_collisions``,
``group_state`` and ``virtual_joint``; ``passive_joint``, ``joint_property`` and
``link_sphere_approximation`` are accepted and not used. Any other element or attribute is an error.

Every error is a :class:`~vkc_up.errors.RobotError` that names the file, the source line and the
element, e.g. ``arm.srdf:7: <group name="arm">: chain tip 'x' is not a link of the URDF``, because a
hand-edited SRDF is usually wrong in one line and the user should not have to search for it.

A group resolves to an ordered joint list against a :class:`~vkc_up.kinematics.tree.KinematicTree`
(:func:`group_joints`): members in document order; a chain contributes the joints on the path from
its base to its tip, a link its parent joint, a subgroup its own resolution; only movable joints are
kept, each once.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from vkc_up import input_files
from vkc_up.errors import RobotError, brief
from vkc_up.kinematics.tree import KinematicTree

#: Virtual joint types MoveIt writes.
VIRTUAL_JOINT_TYPES = ("fixed", "planar", "floating")
#: Top-level elements read but not used by vkc_up.
_IGNORED = ("passive_joint", "joint_property", "link_sphere_approximation")


@dataclass(frozen=True)
class Member:
    """One member of a group: ``kind`` is ``joint``, ``link``, ``chain`` or ``group``.

    ``names`` is ``(name,)``, or ``(base_link, tip_link)`` for a chain.
    """

    kind: str
    names: tuple[str, ...]
    line: int


@dataclass(frozen=True)
class Group:
    """A planning group: its members in document order."""

    name: str
    members: tuple[Member, ...]
    line: int


@dataclass(frozen=True)
class EndEffector:
    """An ``end_effector``: the group ``group`` hangs from ``parent_link`` (of ``parent_group``)."""

    name: str
    parent_link: str
    group: str
    parent_group: str | None
    line: int


@dataclass(frozen=True)
class DisabledCollision:
    """A ``disable_collisions`` pair and the reason the setup assistant gave (Adjacent, Never, ...)."""

    link1: str
    link2: str
    reason: str
    line: int


@dataclass(frozen=True)
class GroupState:
    """A named configuration of a group: ``values`` as ``((joint, value), ...)`` in document order."""

    name: str
    group: str
    values: tuple[tuple[str, float], ...]
    line: int

    def as_dict(self) -> dict[str, float]:
        """The joint values as a dict."""
        return dict(self.values)


@dataclass(frozen=True)
class VirtualJoint:
    """A ``virtual_joint`` connecting ``child_link`` to the frame ``parent_frame``."""

    name: str
    type: str
    parent_frame: str
    child_link: str
    line: int


@dataclass(frozen=True)
class Srdf:
    """A parsed SRDF file; ``source`` is the file path (or ``<srdf string>``) used in messages."""

    name: str
    source: str
    groups: Mapping[str, Group]
    end_effectors: tuple[EndEffector, ...]
    disabled_collisions: tuple[DisabledCollision, ...]
    group_states: tuple[GroupState, ...]
    virtual_joints: tuple[VirtualJoint, ...]

    def where(self, line: int, tag: str, name: str | None = None) -> str:
        """``<file>:<line>: <tag name="...">`` for a message."""
        label = f'<{tag} name="{name}">' if name is not None else f"<{tag}>"
        return f"{self.source}:{line}: {label}"


class _Reader:
    """Attribute access that fails naming the file, line and element."""

    def __init__(self, source: str) -> None:
        self.source = source

    def where(self, el, name: str | None = None) -> str:
        label = f'<{el.tag} name="{name}">' if name is not None else f"<{el.tag}>"
        return f"{self.source}:{el.sourceline}: {label}"

    def attrs(self, el, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict[str, str | None]:
        where = self.where(el, el.get("name"))
        unknown = sorted(set(el.attrib) - set(required) - set(optional))
        if unknown:
            raise RobotError(f"{where}: unknown attribute {brief(unknown[0])} "
                             f"(known: {', '.join(required + optional)})")
        out: dict[str, str | None] = {}
        for key in required:
            value = el.get(key)
            if not value:
                raise RobotError(f"{where}: missing attribute {key!r}")
            out[key] = value
        for key in optional:
            out[key] = el.get(key) or None
        return out

    def children(self, el, allowed: tuple[str, ...]):
        for child in el:
            if child.tag not in allowed:
                raise RobotError(f"{self.where(child)}: unexpected element inside <{el.tag}> "
                                 f"(allowed: {', '.join(allowed)})")
            yield child


def _read_bytes(path_or_string: str | os.PathLike) -> tuple[bytes, str]:
    if isinstance(path_or_string, str) and path_or_string.lstrip().startswith("<"):
        return path_or_string.encode(), "<srdf string>"
    path = Path(path_or_string)
    return input_files.read_bytes(path, "SRDF", input_files.MAX_SRDF_BYTES, RobotError), str(path)


def _group(r: _Reader, el) -> Group:
    a = r.attrs(el, ("name",))
    members = []
    for child in r.children(el, ("joint", "link", "chain", "group")):
        if child.tag == "chain":
            c = r.attrs(child, ("base_link", "tip_link"))
            members.append(Member("chain", (c["base_link"], c["tip_link"]), child.sourceline))
        else:
            members.append(Member(child.tag, (r.attrs(child, ("name",))["name"],), child.sourceline))
    return Group(a["name"], tuple(members), el.sourceline)


def _group_state(r: _Reader, el) -> GroupState:
    a = r.attrs(el, ("name", "group"))
    values = []
    for child in r.children(el, ("joint",)):
        j = r.attrs(child, ("name", "value"))
        try:
            value = float(j["value"])
        except ValueError:
            raise RobotError(f"{r.where(child, j['name'])}: value {brief(j['value'])} is not one number") from None
        values.append((j["name"], value))
    return GroupState(a["name"], a["group"], tuple(values), el.sourceline)


def _end_effector(r: _Reader, el) -> EndEffector:
    a = r.attrs(el, ("name", "parent_link", "group"), ("parent_group",))
    list(r.children(el, ()))
    return EndEffector(a["name"], a["parent_link"], a["group"], a["parent_group"], el.sourceline)


def _disabled(r: _Reader, el) -> DisabledCollision:
    a = r.attrs(el, ("link1", "link2"), ("reason",))
    return DisabledCollision(a["link1"], a["link2"], a["reason"] or "", el.sourceline)


def _virtual_joint(r: _Reader, el) -> VirtualJoint:
    a = r.attrs(el, ("name", "type", "parent_frame", "child_link"))
    if a["type"] not in VIRTUAL_JOINT_TYPES:
        raise RobotError(f"{r.where(el, a['name'])}: type {brief(a['type'])} is not one of "
                         f"{', '.join(VIRTUAL_JOINT_TYPES)}")
    return VirtualJoint(a["name"], a["type"], a["parent_frame"], a["child_link"], el.sourceline)


_READERS = {"group": _group, "group_state": _group_state, "end_effector": _end_effector,
            "disable_collisions": _disabled, "virtual_joint": _virtual_joint}


def parse_srdf(path_or_string: str | os.PathLike) -> Srdf:
    """Parse an SRDF file (or an XML string starting with ``<``) strictly.

    Raises:
        RobotError: not XML, the root is not ``<robot>``, an unknown element or attribute, a missing
            attribute, a value that is not a number, two groups of one name, a virtual joint type MoveIt
            does not know; the message names the file, line and element.
    """
    from lxml import etree

    from vkc_up.kinematics.urdf_source import normalize_xml_declaration

    data, source = _read_bytes(path_or_string)
    try:
        root = etree.fromstring(normalize_xml_declaration(data),
                                parser=etree.XMLParser(resolve_entities=False, remove_comments=True))
    except etree.XMLSyntaxError as err:
        raise RobotError(f"{source}: not valid XML: {err}") from None
    r = _Reader(source)
    if root.tag != "robot":
        raise RobotError(f"{r.where(root)}: root element is <{root.tag}>, expected <robot>")
    parsed: dict[str, list] = {tag: [] for tag in _READERS}
    for el in r.children(root, (*_READERS, *_IGNORED)):
        if el.tag in _READERS:
            parsed[el.tag].append(_READERS[el.tag](r, el))
    groups: dict[str, Group] = {}
    for g in parsed["group"]:
        if g.name in groups:
            raise RobotError(f"{source}:{g.line}: <group name=\"{g.name}\">: a second group of this name "
                             f"(first at line {groups[g.name].line})")
        groups[g.name] = g
    return Srdf(root.get("name") or "", source, groups, tuple(parsed["end_effector"]),
                tuple(parsed["disable_collisions"]), tuple(parsed["group_state"]), tuple(parsed["virtual_joint"]))


def _chain_joints(tree: KinematicTree, base: str, tip: str) -> list[str] | None:
    """Joint names on the path base -> tip (base an ancestor of tip), or None if it is not."""
    path = []
    link = tip
    while link != base:
        j = tree.parent_joint.get(link)
        if j is None:
            return None
        path.append(j.name)
        link = j.parent
    return path[::-1]


def _member_joints(srdf: Srdf, group: Group, m: Member, tree: KinematicTree, stack: tuple[str, ...]) -> list[str]:
    where = srdf.where(m.line, "group", group.name)
    if m.kind == "joint":
        if m.names[0] not in tree.joints:
            raise RobotError(f"{where}: joint {brief(m.names[0])} is not a joint of the URDF")
        return [m.names[0]]
    if m.kind == "link":
        if m.names[0] not in tree.links:
            raise RobotError(f"{where}: link {brief(m.names[0])} is not a link of the URDF")
        j = tree.parent_joint.get(m.names[0])
        return [] if j is None else [j.name]
    if m.kind == "chain":
        base, tip = m.names
        for role, link in (("base", base), ("tip", tip)):
            if link not in tree.links:
                raise RobotError(f"{where}: chain {role} {brief(link)} is not a link of the URDF")
        path = _chain_joints(tree, base, tip)
        if path is None:
            raise RobotError(f"{where}: chain tip {tip!r} is not below chain base {base!r} in the URDF")
        return path
    return _resolve(srdf, m.names[0], tree, stack, where)


def _resolve(srdf: Srdf, name: str, tree: KinematicTree, stack: tuple[str, ...], where: str) -> list[str]:
    if name not in srdf.groups:
        raise RobotError(f"{where}: no group {brief(name)} in the SRDF (groups: {', '.join(srdf.groups) or 'none'})")
    if name in stack:
        raise RobotError(f"{where}: subgroups form a cycle: {' -> '.join((*stack, name))}")
    group = srdf.groups[name]
    out: list[str] = []
    for m in group.members:
        for j in _member_joints(srdf, group, m, tree, (*stack, name)):
            if j not in out:
                out.append(j)
    return out


def group_joints(srdf: Srdf, name: str, tree: KinematicTree) -> tuple[str, ...]:
    """The movable joints of group ``name``, ordered as the SRDF lists its members (chains base to tip).

    Raises:
        RobotError: no such group, a member naming a link or joint the URDF lacks, a chain whose tip
            is not below its base, a cycle of subgroups.
    """
    joints = _resolve(srdf, name, tree, (), f"{srdf.source}: group {name!r}")
    return tuple(j for j in joints if tree.joints[j].movable)


def validate_srdf(srdf: Srdf, tree: KinematicTree) -> None:
    """Check every name the SRDF uses against the URDF's tree.

    Raises:
        RobotError: a group member, end effector, disabled pair, group state or virtual joint naming
            a link, joint or group that does not exist; the message names the file, line and element.
    """
    for g in srdf.groups:
        group_joints(srdf, g, tree)
    for e in srdf.end_effectors:
        where = srdf.where(e.line, "end_effector", e.name)
        if e.parent_link not in tree.links:
            raise RobotError(f"{where}: parent_link {brief(e.parent_link)} is not a link of the URDF")
        for role, g in (("group", e.group), ("parent_group", e.parent_group)):
            if g is not None and g not in srdf.groups:
                raise RobotError(f"{where}: {role} {brief(g)} is not a group of the SRDF")
    for d in srdf.disabled_collisions:
        for link in (d.link1, d.link2):
            if link not in tree.links:
                raise RobotError(f"{srdf.where(d.line, 'disable_collisions')}: link {brief(link)} "
                                 "is not a link of the URDF")
    for s in srdf.group_states:
        where = srdf.where(s.line, "group_state", s.name)
        if s.group not in srdf.groups:
            raise RobotError(f"{where}: group {brief(s.group)} is not a group of the SRDF")
        for j, _ in s.values:
            if j not in tree.joints:
                raise RobotError(f"{where}: joint {brief(j)} is not a joint of the URDF")
    for v in srdf.virtual_joints:
        if v.child_link not in tree.links:
            raise RobotError(f"{srdf.where(v.line, 'virtual_joint', v.name)}: child_link "
                             f"{brief(v.child_link)} is not a link of the URDF")
