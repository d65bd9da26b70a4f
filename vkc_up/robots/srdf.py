"""SRDF (the Semantic Robot Description Format) as MoveIt's setup assistant writes it.

No maintained, pip-installable SRDF parser exists outside ROS (``srdfdom`` ships with ROS only), and
the format is small, so this is a parser on lxml. It reads ``group`` (``joint``, ``link``, ``chain
base_link / tip_link`` and subgroups ``group``), ``end_effector``, ``disable_collisions``,
``group_state``, ``virtual_joint``, ``passive_joint`` and MoveIt 2's ``disable_default_collisions``
(every pair of that link is off) and ``enable_collisions`` (a pair back on); ``joint_property`` and
``link_sphere_approximation`` are accepted and not used. Any other element (``<gripper>``, a
vendor's extension) is skipped with a warning naming the element and line (:attr:`Srdf.warnings`); an
unknown attribute of a known element is an error (a typo would silently change the meaning).

Every error is a :class:`~vkc_up.errors.RobotError` that names the file, the source line and the
element, e.g. ``arm.srdf:7: <group name="arm">: chain tip 'x' is not a link of the URDF``, because a
hand-edited SRDF is usually wrong in one line and the user should not have to search for it.

A group resolves to an ordered joint list against a :class:`~vkc_up.kinematics.tree.KinematicTree`
(:func:`group_joints`): members in document order; a chain contributes the joints on the path from
its base to its tip, a link its parent joint, a subgroup its own resolution; only independent movable
joints are kept, each once. A member naming a ``virtual_joint`` (PR2's ``base`` group holds its planar
``world_joint``) contributes nothing: the virtual planar base stands for it. Groups are checked when
they are used (:func:`validate_srdf` with ``used``); a group nobody uses that does not fit the URDF
gives a warning, as does a group state or end effector naming what the URDF lacks.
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
_IGNORED = ("joint_property", "link_sphere_approximation")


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
class LinkRule:
    """A ``disable_default_collisions`` link (every pair with it is off) or a ``passive_joint`` name."""

    name: str
    reason: str
    line: int


@dataclass(frozen=True)
class Srdf:
    """A parsed SRDF file; ``source`` is the file path (or ``<srdf string>``) used in messages.

    ``enabled_collisions`` are MoveIt 2's ``enable_collisions`` pairs (they win over the disabled
    ones); ``warnings`` are the elements skipped, one line each with file and line.
    """

    name: str
    source: str
    groups: Mapping[str, Group]
    end_effectors: tuple[EndEffector, ...]
    disabled_collisions: tuple[DisabledCollision, ...]
    group_states: tuple[GroupState, ...]
    virtual_joints: tuple[VirtualJoint, ...]
    passive_joints: tuple[LinkRule, ...] = ()
    default_disabled: tuple[LinkRule, ...] = ()
    enabled_collisions: tuple[DisabledCollision, ...] = ()
    warnings: tuple[str, ...] = ()

    def where(self, line: int, tag: str, name: str | None = None) -> str:
        """``<file>:<line>: <tag name="...">`` for a message."""
        label = f'<{tag} name="{name}">' if name is not None else f"<{tag}>"
        return f"{self.source}:{line}: {label}"


class _Reader:
    """Attribute access that fails naming the file, line and element; unknown elements are skipped
    into :attr:`warnings`."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.warnings: list[str] = []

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
            if not isinstance(child.tag, str):  # a processing instruction
                continue
            if child.tag not in allowed:
                self.warnings.append(f"{self.where(child)}: unknown element inside <{el.tag}>, skipped "
                                     f"(known: {', '.join(allowed) or 'none'})")
                continue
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


def _link_rule(r: _Reader, el) -> LinkRule:
    if el.tag == "passive_joint":
        return LinkRule(r.attrs(el, ("name",))["name"], "", el.sourceline)
    a = r.attrs(el, ("link",), ("reason",))
    return LinkRule(a["link"], a["reason"] or "", el.sourceline)


_READERS = {"group": _group, "group_state": _group_state, "end_effector": _end_effector,
            "disable_collisions": _disabled, "virtual_joint": _virtual_joint, "passive_joint": _link_rule,
            "disable_default_collisions": _link_rule, "enable_collisions": _disabled}


def parse_srdf(path_or_string: str | os.PathLike) -> Srdf:
    """Parse an SRDF file (or an XML string starting with ``<``) strictly.

    Raises:
        RobotError: not XML, the root is not ``<robot>``, an unknown attribute, a missing attribute, a value that is not a number, two groups of one name, a virtual joint type MoveIt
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
                tuple(parsed["disable_collisions"]), tuple(parsed["group_state"]), tuple(parsed["virtual_joint"]),
                passive_joints=tuple(parsed["passive_joint"]),
                default_disabled=tuple(parsed["disable_default_collisions"]),
                enabled_collisions=tuple(parsed["enable_collisions"]), warnings=tuple(r.warnings))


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
        if any(v.name == m.names[0] for v in srdf.virtual_joints):
            return []  # the virtual planar base stands for it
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
    return tuple(j for j in joints if tree.joints[j].movable and tree.joints[j].mimic is None)


def _end_effector_problem(srdf: Srdf, e: EndEffector, tree: KinematicTree) -> str | None:
    if e.parent_link not in tree.links:
        return f"parent_link {brief(e.parent_link)} is not a link of the URDF"
    for role, g in (("group", e.group), ("parent_group", e.parent_group)):
        if g is not None and g not in srdf.groups:
            return f"{role} {brief(g)} is not a group of the SRDF"
    return None


def _state_problem(srdf: Srdf, s: GroupState, tree: KinematicTree) -> str | None:
    if s.group not in srdf.groups:
        return f"group {brief(s.group)} is not a group of the SRDF"
    missing = next((j for j, _ in s.values if j not in tree.joints), None)
    return None if missing is None else f"joint {brief(missing)} is not a joint of the URDF"


def _check_links(srdf: Srdf, tree: KinematicTree) -> None:
    """Collision rules and virtual joints name links of the URDF, used or not (a typo changes them)."""
    pairs = [(d, "disable_collisions") for d in srdf.disabled_collisions]
    pairs += [(d, "enable_collisions") for d in srdf.enabled_collisions]
    for d, tag in pairs:
        for link in (d.link1, d.link2):
            if link not in tree.links:
                raise RobotError(f"{srdf.where(d.line, tag)}: link {brief(link)} is not a link of the URDF")
    for rule in srdf.default_disabled:
        if rule.name not in tree.links:
            raise RobotError(f"{srdf.where(rule.line, 'disable_default_collisions')}: link {brief(rule.name)} "
                             "is not a link of the URDF")
    for v in srdf.virtual_joints:
        if v.child_link not in tree.links:
            raise RobotError(f"{srdf.where(v.line, 'virtual_joint', v.name)}: child_link "
                             f"{brief(v.child_link)} is not a link of the URDF")


def validate_srdf(srdf: Srdf, tree: KinematicTree, used: tuple[str, ...] | None = None) -> list[str]:
    """Check the names the SRDF uses against the URDF's tree.

    Args:
        srdf: the parsed file.
        tree: the URDF's tree.
        used: the groups the robot file uses (its planning group, the hand's group); ``None`` checks
            every group strictly.

    Returns:
        Warnings (one line each, with file and line): unused groups that do not fit the URDF, end
        effectors and group states naming what the URDF lacks or an unused group.

    Raises:
        RobotError: a used group that does not resolve (or its end effector or state naming what the
            URDF lacks), a disabled / enabled pair or a ``disable_default_collisions`` naming a link the
            URDF lacks, a virtual joint whose child is not a link of the URDF; the message names the
            file, line and element.
    """
    def strict(group: str | None) -> bool:
        return used is None or group in used

    warnings: list[str] = []
    for g in srdf.groups:
        try:
            group_joints(srdf, g, tree)
        except RobotError as err:
            if strict(g):
                raise
            warnings.append(f"{err} (group {g!r} is not used: skipped)")
    checks = [(srdf.where(e.line, "end_effector", e.name), e.group, _end_effector_problem(srdf, e, tree))
              for e in srdf.end_effectors]
    checks += [(srdf.where(s.line, "group_state", s.name), s.group, _state_problem(srdf, s, tree))
               for s in srdf.group_states]
    for where, group, problem in checks:
        if problem is not None:
            if strict(group):
                raise RobotError(f"{where}: {problem}")
            warnings.append(f"{where}: {problem} (skipped)")
    _check_links(srdf, tree)
    return warnings


def usable_states(srdf: Srdf, tree: KinematicTree) -> tuple[GroupState, ...]:
    """The group states whose group exists and whose joints are all independent joints of the URDF."""
    return tuple(s for s in srdf.group_states if s.group in srdf.groups and all(
        j in tree.joints and tree.joints[j].movable and tree.joints[j].mimic is None for j, _ in s.values))
